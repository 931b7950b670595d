"""run_companion() in a thread of this process, against a scripted autopilot on loopback UDP.

What the loop promises (its docstring): it runs until ``max_wall_s`` or until ``stop`` is set,
ticks the mission controller on the autopilot's time steps (the companion reaches READY on a
vehicle on the ground whose home and origin are known, and says so in its HEARTBEAT),
answers each lockstep step request (TIMESYNC tc1 = 0) echoing ts1, and a ``restarted``
companion counts its starts from RESTARTED_STARTS and reports the reason in status().
"""

from __future__ import annotations

import os
import threading
import time
from typing import Any, Iterator

import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion import mission_controller as mcmod  # noqa: E402
from bambi_fw.companion.mission_controller import McState, companion_mode_starts, decode_companion_mode, \
    run_companion  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from tests.unit.test_companion_vehicle_link import Autopilot  # noqa: E402

M = dialect()
HOME_E7 = (464_528_950, 114_909_200)


class Run:
    """run_companion in a thread; ``result`` is its status() once it returned."""

    def __init__(self, ap: Autopilot, **kw: Any) -> None:
        self.stop = threading.Event()
        self.result: dict[str, Any] | None = None
        self.error: BaseException | None = None
        kw.setdefault("stop", self.stop)
        self.t0 = time.monotonic()
        self.t_end = float("nan")

        def run() -> None:
            try:
                self.result = run_companion(f"udpout:127.0.0.1:{ap.port}", **kw)
            except BaseException as exc:  # pragma: no cover - reported by the test
                self.error = exc
            self.t_end = time.monotonic()

        self.thread = threading.Thread(target=run, daemon=True)
        self.thread.start()

    def join(self, timeout_s: float = 10.0) -> dict[str, Any]:
        self.thread.join(timeout_s)
        assert not self.thread.is_alive(), "run_companion did not return"
        assert self.error is None, self.error
        assert self.result is not None
        return self.result


@pytest.fixture
def ap() -> Iterator[Autopilot]:
    a = Autopilot()
    yield a
    a.sock.close()


def _telemetry(ap: Autopilot, t_ms: int) -> None:
    """One autopilot time step of a disarmed vehicle on the ground with home and origin."""
    ap.send(M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                        pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, pm.LOITER.custom_mode,
                                        M.MAV_STATE_STANDBY, 3))
    ap.send(M.MAVLink_extended_sys_state_message(0, 1))
    ap.send(M.MAVLink_global_position_int_message(t_ms, *HOME_E7, 500_000, 0, 0, 0, 0, 0))
    ap.send(M.MAVLink_home_position_message(*HOME_E7, 500_000, 0, 0, 0, [1, 0, 0, 0], 0, 0, 0))
    ap.send(M.MAVLink_gps_global_origin_message(*HOME_E7, 500_000))


def _companion_heartbeats(msgs: list[Any]) -> list[Any]:
    return [m for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 240]


def _until_ready(ap: Autopilot, run: Run, timeout_s: float = 8.0, lockstep: bool = False) -> list[Any]:
    """Act as the autopilot until the companion heartbeats READY; returns everything received."""
    got: list[Any] = []
    end = time.monotonic() + timeout_s
    t_ms = 1000
    while time.monotonic() < end:
        got.extend(ap.receive(0.05))
        if ap.peer is None:
            continue
        t_ms += 20
        _telemetry(ap, t_ms)
        if lockstep:
            ap.send(M.MAVLink_timesync_message(0, t_ms * 1_000_000))
        if any(decode_companion_mode(h.custom_mode)[0] is McState.READY for h in _companion_heartbeats(got)):
            return got
    raise AssertionError("the companion never heartbeated READY")


def test_the_loop_ticks_on_telemetry_to_ready_and_ends_when_stop_is_set(ap: Autopilot) -> None:
    run = Run(ap, max_wall_s=30.0)
    got = _until_ready(ap, run)
    hb = _companion_heartbeats(got)[-1]
    assert hb.type == M.MAV_TYPE_ONBOARD_CONTROLLER
    assert companion_mode_starts(hb.custom_mode) == 0  # a first start
    assert any(m.get_type() == "STATUSTEXT" and m.text.startswith("BB_READY") for m in got)
    t_stop = time.monotonic()
    run.stop.set()
    status = run.join()
    assert run.t_end - t_stop < 3.0  # long before max_wall_s
    assert status["state"] == "READY" and status["restarted"] is None
    assert [h[1] for h in status["history"]] == ["READY"]


def test_the_loop_ends_after_max_wall_s(ap: Autopilot) -> None:
    run = Run(ap, max_wall_s=1.0, stop=None)
    status = run.join(timeout_s=10.0)
    took = run.t_end - run.t0
    assert 0.9 <= took < 5.0
    assert status["state"] == "INIT"  # no telemetry: never ready


def test_a_restarted_companion_counts_from_restarted_starts_and_says_why(ap: Autopilot) -> None:
    run = Run(ap, max_wall_s=30.0, restarted="exit 9")
    got = _until_ready(ap, run)
    hb = _companion_heartbeats(got)[-1]
    assert companion_mode_starts(hb.custom_mode) == 0x80
    run.stop.set()
    status = run.join()
    assert status["restarted"] == "exit 9"


def test_lockstep_answers_every_step_request_echoing_ts1(ap: Autopilot) -> None:
    run = Run(ap, max_wall_s=30.0, lockstep=True)
    got = _until_ready(ap, run, lockstep=True)
    # a few more steps, each answered once
    asked = []
    for k in range(5):
        ts1 = 9_000_000_000 + k
        asked.append(ts1)
        ap.send(M.MAVLink_timesync_message(0, ts1))
        end = time.monotonic() + 2.0
        while time.monotonic() < end and not any(m.get_type() == "TIMESYNC" and m.ts1 == ts1 for m in got):
            got.extend(ap.receive(0.05))
    run.stop.set()
    run.join()
    answers = [m.ts1 for m in got if m.get_type() == "TIMESYNC" and m.ts1 in asked]
    assert answers == asked
    assert all(m.tc1 > 0 for m in got if m.get_type() == "TIMESYNC")


def test_without_lockstep_step_requests_are_not_answered(ap: Autopilot) -> None:
    run = Run(ap, max_wall_s=30.0)
    got = _until_ready(ap, run, lockstep=True)
    time.sleep(0.2)
    got.extend(ap.receive(0.2))
    run.stop.set()
    run.join()
    assert not [m for m in got if m.get_type() == "TIMESYNC"]


class TickLog:
    """Wraps MissionController.tick: what the loop saw each time it ticked the controller."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, on_tick: Any = None) -> None:
        self.rows: list[tuple[float, int | None, int]] = []  # (t_s, step_request, inbox length)
        original = mcmod.MissionController.tick
        log = self

        def tick(mc: Any) -> None:
            log.rows.append((mc.link.state.t_s, mc.link.step_request, len(mc.link.inbox)))
            if on_tick is not None:
                on_tick(mc)
            original(mc)

        monkeypatch.setattr(mcmod.MissionController, "tick", tick)


def _steps(ap: Autopilot, got: list[Any], t_ms: int, n: int, lockstep: bool = False) -> int:
    """n more autopilot time steps, 40 ms apart; returns the last time_boot_ms sent."""
    for _ in range(n):
        t_ms += 20
        _telemetry(ap, t_ms)
        if lockstep:
            ap.send(M.MAVLink_timesync_message(0, t_ms * 1_000_000))
        got.extend(ap.receive(0.04))
    return t_ms


def test_one_tick_per_autopilot_time_step_and_none_in_between(ap: Autopilot, monkeypatch: pytest.MonkeyPatch) -> None:
    """Between two time steps the loop polls many times (10 ms each): it must tick the
    controller once per new autopilot time (time_boot_ms), not once per poll."""
    ticks = TickLog(monkeypatch)
    run = Run(ap, max_wall_s=30.0)
    got = _until_ready(ap, run)
    n0 = len(ticks.rows)
    _steps(ap, got, 100_000, 25)
    time.sleep(0.3)  # no telemetry: no tick
    run.stop.set()
    run.join()
    rows = ticks.rows[n0:]
    times = [r[0] for r in rows]
    assert all(r[2] == 0 for r in rows)  # no command arrived: every tick is a time step
    assert times == sorted(set(times)), "two ticks on the same autopilot time"
    assert len(rows) >= 10  # 25 steps 40 ms apart, polled every 10 ms: most get their tick
    assert max(times) == pytest.approx((100_000 + 25 * 20) / 1000.0)


def test_a_command_is_answered_without_waiting_for_the_next_time_step(ap: Autopilot) -> None:
    """The autopilot's time stands still (no telemetry after READY); a 2720 with a param1
    outside {0, 1} still gets its COMMAND_ACK (DENIED, param 1) at once."""
    run = Run(ap, max_wall_s=30.0)
    got = _until_ready(ap, run)
    time.sleep(0.3)  # the companion has ticked the last time step it was sent
    ap.receive(0.1)
    ap.send(M.MAVLink_command_long_message(1, 240, 2720, 0, 5, 0, 0, 0, 0, 0, 0), src=(255, 190))
    t_sent = time.monotonic()
    end = t_sent + 4.0
    acks: list[Any] = []
    while time.monotonic() < end and not acks:
        acks = [m for m in ap.receive(0.05) if m.get_type() == "COMMAND_ACK"]
    t_ack = time.monotonic()
    run.stop.set()
    status = run.join()
    assert acks and acks[0].command == 2720 and acks[0].result == M.MAV_RESULT_DENIED
    assert acks[0].result_param2 == 1  # the field at fault: param1
    assert t_ack - t_sent < 3.0  # at once in fact; the bound leaves room for a loaded machine
    assert status["denied"] == 1


def test_lockstep_ticks_once_per_step_request(ap: Autopilot, monkeypatch: pytest.MonkeyPatch) -> None:
    """In lockstep the controller steps once per step request (a new ts1), whatever else
    arrives; a request repeated with the same ts1 (the autopilot did not get our answer) is
    answered again but not stepped twice."""
    ticks = TickLog(monkeypatch)
    run = Run(ap, max_wall_s=30.0, lockstep=True)
    got = _until_ready(ap, run, lockstep=True)
    time.sleep(0.3)  # the last step of _until_ready is ticked and answered
    got.extend(ap.receive(0.1))
    n0 = len(ticks.rows)
    asked = []
    answers: dict[int, int] = {}
    for k in range(6):
        ts1 = 7_000_000_000 + k
        asked.append(ts1)
        for _ in range(2):  # the request, then the same request again
            ap.send(M.MAVLink_timesync_message(0, ts1))
            seen = answers.get(ts1, 0)
            end = time.monotonic() + 2.0
            while time.monotonic() < end and answers.get(ts1, 0) == seen:
                for m in ap.receive(0.05):
                    if m.get_type() == "TIMESYNC":
                        answers[m.ts1] = answers.get(m.ts1, 0) + 1
        # telemetry of the same step (no new request): no further tick
        _telemetry(ap, 200_000 + k)
        time.sleep(0.05)
    time.sleep(0.2)
    n_steps = len(ticks.rows)
    # a command, then the last request again: the command is stepped in that request
    ap.send(M.MAVLink_command_long_message(1, 240, 2720, 0, 5, 0, 0, 0, 0, 0, 0), src=(255, 190))
    time.sleep(0.1)
    ap.send(M.MAVLink_timesync_message(0, asked[-1]))
    end = time.monotonic() + 2.0
    acks: list[Any] = []
    while time.monotonic() < end and not acks:
        acks = [m for m in ap.receive(0.05) if m.get_type() == "COMMAND_ACK"]
    run.stop.set()
    run.join()
    steps = [r[1] for r in ticks.rows[n0:n_steps]]
    assert steps == asked
    assert acks and acks[0].result == M.MAV_RESULT_DENIED
    assert [answers.get(a, 0) for a in asked] == [2] * len(asked)


def test_a_fault_in_the_link_is_a_fault_and_the_loop_goes_on(ap: Autopilot, monkeypatch: pytest.MonkeyPatch) -> None:
    """An exception out of VehicleLink.poll (e.g. a reply that cannot be packed) goes to
    MissionController.fault with where="link" and does not end the loop: the companion
    still reaches READY and still ends only when asked to."""
    from bambi_fw.companion import vehicle

    original = vehicle.VehicleLink.poll
    calls = {"n": 0}

    def poll(link: Any, timeout_s: float = 0.0) -> Any:
        calls["n"] += 1
        if calls["n"] == 3:
            raise OverflowError("cannot pack 2**40 into uint16")
        return original(link, timeout_s)

    monkeypatch.setattr(vehicle.VehicleLink, "poll", poll)
    run = Run(ap, max_wall_s=30.0)
    got = _until_ready(ap, run)
    assert any(m.get_type() == "STATUSTEXT" and "fault" in m.text for m in got)
    run.stop.set()
    status = run.join()
    assert status["faults"] == 1
    assert [f[2] for f in status["fault_log"]] == ["link: OverflowError: cannot pack 2**40 into uint16"]
    assert calls["n"] > 10


def test_stop_after_missions_lingers_then_returns(ap: Autopilot, monkeypatch: pytest.MonkeyPatch) -> None:
    """Once missions_completed reaches stop_after_missions the loop stays FINAL_LINGER_S
    longer (heartbeating: the ground station learns the end from it) and then returns,
    long before max_wall_s."""
    marked: dict[str, float] = {}

    def complete_once_ready(mc: Any) -> None:
        if mc.state is McState.READY and "t" not in marked:
            mc.missions_completed = 1  # as the end of a mission would
            marked["t"] = time.monotonic()

    TickLog(monkeypatch, on_tick=complete_once_ready)
    run = Run(ap, max_wall_s=30.0, stop=None, stop_after_missions=1)
    late_heartbeats = 0
    t_ms = 1000
    while run.thread.is_alive() and time.monotonic() - run.t0 < 20.0:
        got = ap.receive(0.05)
        if "t" in marked and time.monotonic() > marked["t"] + 1.0:
            late_heartbeats += len(_companion_heartbeats(got))
        if ap.peer is not None:
            t_ms += 20
            _telemetry(ap, t_ms)
    status = run.join(timeout_s=1.0)
    assert status["missions_completed"] == 1
    linger = run.t_end - marked["t"]
    assert mcmod.FINAL_LINGER_S - 0.05 <= linger < mcmod.FINAL_LINGER_S + 5.0  # max_wall_s is 30 s
    assert late_heartbeats >= 1, "no heartbeat while lingering"


def test_the_loop_flies_the_configuration_and_signs_with_the_key_it_is_given(ap: Autopilot) -> None:
    # GIVEN a configuration that makes INIT fail once, and a signing key
    from bambi_fw.companion.mission_controller import McConfig

    key = bytes(range(32))
    run = Run(ap, max_wall_s=30.0, cfg=McConfig(inject_fault="raise:INIT"), signing_key=key)
    raw: list[bytes] = []
    end = time.monotonic() + 8.0
    while time.monotonic() < end and not raw:
        try:
            data, ap.peer = ap.sock.recvfrom(65535)
            raw.append(data)
        except OSError:
            pass
    assert raw, "the companion sent nothing"
    # THEN what it sends is signed (MAVLink 2 incompat flag 0x01) ...
    assert raw[0][0] == 0xFD and raw[0][2] & 0x01
    run.stop.set()
    status = run.join()
    # ... and the configuration is the one it was given: the injected fault happened at the
    # first tick (INIT ticks once before any telemetry)
    assert status["faults"] == 1 and status["fault_log"][0][1] == "INIT"
