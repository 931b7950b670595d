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
