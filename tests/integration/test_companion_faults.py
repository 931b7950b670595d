"""Stale obstacle data and the companion behind a faulty link.

Stale: GIVEN the SITL airborne with its lidar publishing, WHEN the lidar driver stops for 2 s
(simulated), THEN OBSTACLE_DISTANCE stops and COLLISION_AVOIDANCE_STATUS carries the STALE
flag within the module's timeout_s, and the flag clears when the scans come back.

Companion: GIVEN the SITL and the ground station as in the mission, and the companion behind a
link proxy (5 % drop, duplicates and reordering both ways), WHEN the setpoints are blacked out
for 2 s during the coverage flight and the scans for 2 s, THEN the SITL holds (COM_OF_LOSS_T),
the companion hovers, gets OFFBOARD back and completes the mission, and flags the stale scans;
WHEN the setpoints are blacked out for good, THEN the companion gives up after its bounded
OFFBOARD retries, the vehicle returns (RTL) and lands, and the companion is READY again.
Every wait has a wall-clock deadline.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.avoidance.module import FLAG_STALE  # noqa: E402
from bambi_fw.companion.flight_controller import FcConfig  # noqa: E402
from bambi_fw.companion.mission_controller import decode_companion_mode  # noqa: E402
from bambi_fw.companion.supervisor import last_json  # noqa: E402
from bambi_fw.gcs import TriggerParams  # noqa: E402
from bambi_fw.gcs.station import GcsResult, connect, run_ground_station  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from bambi_fw.mavlink.proxy import Faults, LinkProxy  # noqa: E402
from bambi_fw.mavlink.sitl import Sitl, SitlConfig  # noqa: E402
from bambi_fw.sitl.pacing import answer_steps  # noqa: E402

from .test_mission import small_field  # noqa: E402

# Every SITL here runs in lockstep (simulated time advances only when the test's watcher and
# the companion have answered the step), so the windows below hold in simulated time however
# loaded the machine is; the wall-clock deadlines only bound a hang.


M = dialect()
SPEED = 8.0
SETPOINT_ID = 84  # SET_POSITION_TARGET_LOCAL_NED
OBSTACLE_ID = 330  # OBSTACLE_DISTANCE
LOSSY = dict(drop=0.05, duplicate=0.05, reorder=0.05, reorder_delay_s=0.02)


def test_lidar_outage_flags_stale() -> None:
    s = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=8.0, world="house", max_wall_s=60, lockstep=True))
    s.start()
    c = connect(s.url)
    answer_steps(c)
    try:
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and c.recv_match(type="HEARTBEAT", blocking=True, timeout=0.3) is None:
            c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        c.mav.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
        c.mav.command_long_send(1, 1, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)

        last_scan_s = [math.nan]  # simulated time of the last OBSTACLE_DISTANCE read

        def watch(until: Any, timeout_s: float) -> tuple[Any, int]:
            """Read until until(msg) (or timeout); returns that message and the OBSTACLE_DISTANCE count."""
            n_od = 0
            end = time.monotonic() + timeout_s
            while time.monotonic() < end:
                m = c.recv_match(blocking=True, timeout=0.05)
                if m is None:
                    continue
                if m.get_type() == "OBSTACLE_DISTANCE":
                    n_od += 1
                    last_scan_s[0] = m.time_usec * 1e-6
                if until(m):
                    return m, n_od
            return None, n_od

        ok, _ = watch(lambda m: m.get_type() == "COLLISION_AVOIDANCE_STATUS" and m.time_usec > 3_000_000
                      and not m.flags & FLAG_STALE, 10)
        assert ok is not None, "no fresh avoidance status while airborne"
        # the SITL waits for this client's answer to the step after ``ok``: the outage starts
        # at exactly the time of ``ok``
        t_out = s.t_s
        assert t_out == pytest.approx(ok.time_usec * 1e-6, abs=1e-6)
        s.inject_lidar_outage(2.0)
        scan_before = last_scan_s[0]
        assert t_out - 0.05 - 1e-6 <= scan_before <= t_out + 1e-6  # scans at 20 Hz
        stale, _ = watch(lambda m: m.get_type() == "COLLISION_AVOIDANCE_STATUS" and m.flags & FLAG_STALE, 5)
        assert stale is not None, "STALE never flagged"
        # the module's timeout_s (0.5 s) after the last scan, at the next status (10 Hz), to the tick
        tick = s.cfg.tick_s
        assert 0.5 - 1e-6 <= stale.time_usec * 1e-6 - scan_before <= 0.5 + 0.1 + tick + 1e-6
        # no scans on the wire during the outage: read to ~1.6 s into it
        _, n_od = watch(lambda m: m.get_type() == "COLLISION_AVOIDANCE_STATUS" and m.time_usec * 1e-6 > t_out + 1.6, 5)
        assert n_od == 0 and s.stats.lidar_outage_scans > 0
        fresh, n_od = watch(lambda m: m.get_type() == "COLLISION_AVOIDANCE_STATUS" and not m.flags & FLAG_STALE, 5)
        assert fresh is not None and fresh.time_usec * 1e-6 >= t_out + 2.0 and n_od > 0
    finally:
        c.close()
        s.stop()


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bambi_fw", *args]


def _stop(p: subprocess.Popen[str]) -> str:
    if p.poll() is None:
        p.terminate()
    try:
        out, _ = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        out, _ = p.communicate(timeout=5)
    return out or ""


@pytest.fixture
def field(tmp_path: Path) -> Path:
    return small_field(tmp_path / "field.geojson")


def fly_through_proxy(tmp: Path, field: Path, blackouts: list[tuple[str, int, float, float]],
                      timeout_s: float = 300.0, blocked_up: frozenset[int] = frozenset(),
                      ) -> tuple[GcsResult, dict[str, Any], dict[str, Any], LinkProxy]:
    """The mission with the companion behind a lossy proxy. ``blackouts``: (direction, msgid,
    start s after COVERAGE_FLIGHT began, duration s; simulated time, inf = for good);
    ``blocked_up``: message ids that never reach the SITL, from the start."""
    up = Faults(**LOSSY, blocked=blocked_up)
    port_file = tmp / "sitl.port"
    sitl = subprocess.Popen(_cli("sitl", "--connect", "udpin:127.0.0.1:0", "--speed", str(SPEED), "--world", "house",
                                 "--port-file", str(port_file), "--max-wall-s", str(timeout_s + 10), "--json",
                                 "--lockstep", "--lockstep-clients", "2"),
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    proxy: LinkProxy | None = None
    companion: subprocess.Popen[str] | None = None
    watcher: Any = None
    res_box: list[GcsResult] = []
    try:
        deadline = time.monotonic() + 20
        while not (port_file.exists() and port_file.read_text().strip()):
            assert time.monotonic() < deadline and sitl.poll() is None, "SITL did not start"
            time.sleep(0.05)
        port = int(port_file.read_text())
        proxy = LinkProxy(("127.0.0.1", port), up=up, down=Faults(**LOSSY), seed=7)
        proxy.start()
        companion = subprocess.Popen(_cli("companion", "--connect", f"udpout:127.0.0.1:{proxy.port}", "--field",
                                          str(field), "--missions", "1", "--max-wall-s", str(timeout_s), "--json", "--lockstep"),
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        trig = TriggerParams(takeoff_alt_m=10.0, ortho_lat_deg=46.452895, ortho_lon_deg=11.4912,
                             ortho_alt_amsl_m=1455.0, scan_alt_m=10.0)
        gcs = threading.Thread(target=lambda: res_box.append(
            run_ground_station(f"udpout:127.0.0.1:{port}", trig, timeout_s=timeout_s)), daemon=True)
        gcs.start()
        # the watcher: a third client of the SITL that times the faults on the autopilot clock
        watcher = connect(f"udpout:127.0.0.1:{port}", component_id=191)
        answer_steps(watcher)  # the blackouts start and end at the step the watcher saw
        t_cov = math.nan
        t_fcu = 0.0
        active: dict[int, float] = {}
        end = time.monotonic() + timeout_s + 5
        hb_wall = -math.inf
        while gcs.is_alive() and time.monotonic() < end:
            if time.monotonic() - hb_wall > 1.0:
                hb_wall = time.monotonic()
                watcher.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            m = watcher.recv_match(blocking=True, timeout=0.05)
            if m is None:
                continue
            if m.get_srcComponent() == 1 and hasattr(m, "time_boot_ms"):
                t_fcu = max(t_fcu, m.time_boot_ms / 1000.0)
            if m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 240 and math.isnan(t_cov):
                st, _ = decode_companion_mode(m.custom_mode)
                if st is not None and st.value == "COVERAGE_FLIGHT":
                    t_cov = t_fcu
            if math.isnan(t_cov):
                continue
            for i, (direction, msgid, start, dur) in enumerate(blackouts):
                on = t_cov + start <= t_fcu < t_cov + start + dur
                if on and i not in active:
                    active[i] = t_fcu
                    proxy.faults[direction] = Faults(blackout=True, msgids=frozenset({msgid}))
                elif not on and i in active and t_fcu >= t_cov + start + dur:
                    del active[i]
                    proxy.faults[direction] = up if direction == "up" else Faults(**LOSSY)
                    blackouts[i] = (direction, msgid, math.inf, 0.0)  # done
        gcs.join(timeout=5)
    finally:
        if watcher is not None:
            watcher.close()
        comp = last_json(_stop(companion)) if companion is not None else {}
        sitl_stats = last_json(_stop(sitl))
        if proxy is not None:
            proxy.stop()
    assert res_box, "ground station did not finish"
    assert proxy is not None
    return res_box[0], comp, sitl_stats, proxy


def _story(res: GcsResult, comp: dict[str, Any]) -> str:
    """What a failed flight did, for the assertion message: the run is not reproducible
    message by message (the proxy's faults meet the scheduler's timing), so say it all."""
    texts = [f"{t:.2f} {'C' if c == 240 else 'A'} {txt}" for t, c, _, txt in res.statustexts[-25:]]
    return (f"wall {res.wall_s:.1f} s, ack tries {res.ack_tries}\nmodes {res.modes}\n"
            f"companion {res.companion_heartbeats}\ncompanion history {comp.get('history')}\n"
            f"last texts:\n  " + "\n  ".join(texts))


def test_companion_recovers_through_lossy_proxy(tmp_path: Path, field: Path) -> None:
    res, comp, sitl, proxy = fly_through_proxy(
        tmp_path, field, [("up", SETPOINT_ID, 3.0, 2.0), ("down", OBSTACLE_ID, 8.0, 2.0)])
    assert res.ack_result == M.MAV_RESULT_ACCEPTED, _story(res, comp)
    assert res.completed and res.landed_disarmed, _story(res, comp)
    assert comp["missions_completed"] == 1 and comp["state"] == "READY", _story(res, comp)
    # the injected loss held the vehicle (the SITL never re-enters OFFBOARD by itself), and
    # the mission still completed: the companion re-requested OFFBOARD. A loss that lands
    # while the flight controller is still switching modes is retried there rather than
    # counted as a loss in flight, so the companion's count is bounded, not equal.
    assert sitl["offboard_failsafes"] >= 1
    assert comp["fc"]["offboard_losses"] <= sitl["offboard_failsafes"]
    assert comp["stale_obstacle_events"] >= 1
    assert proxy.stats.dropped > 0 and proxy.stats.duplicated > 0 and proxy.stats.reordered > 0


def test_companion_aborts_cleanly_when_setpoints_never_arrive(tmp_path: Path, field: Path) -> None:
    # no setpoint ever reaches the SITL (the rest of the link stays lossy): deterministic, as
    # a blackout started on the companion's COVERAGE_FLIGHT heartbeat is not (that heartbeat
    # may be lost, and the first OFFBOARD request then succeed before the blackout)
    res, comp, sitl, _ = fly_through_proxy(tmp_path, field, [], blocked_up=frozenset({SETPOINT_ID}))
    assert not res.completed and res.landed_disarmed, _story(res, comp)
    assert comp["missions_completed"] == 0 and comp["state"] == "READY", _story(res, comp)
    states = [st for _, st in comp["history"]]
    assert states[-3:] == ["COVERAGE_FLIGHT", "MISSION_CANCELLING_RTL", "READY"]
    assert "AUTO.RTL" in [m for _, m in res.modes]
    # the bounded OFFBOARD retries, counted at both ends: the companion asked exactly
    # max_offboard_tries times, mode_change_timeout_s apart after first_points_s (simulated
    # time, lockstep), and the SITL refused what reached it. A request's own retries come 1 s
    # of wall time apart, slower than the next request at 8x, which replaces it: a request
    # whose first copy is lost may never arrive, a duplicated one is refused twice
    fc = FcConfig()
    assert comp["fc"]["offboard_requests"] == fc.max_offboard_tries, _story(res, comp)
    assert 1 <= sitl["offboard_refused"] <= 6 * fc.max_offboard_tries
    t_cov, t_rtl = (t for t, st in comp["history"][-3:-1])
    gave_up_s = fc.first_points_s + fc.max_offboard_tries * fc.mode_change_timeout_s
    assert t_rtl - t_cov == pytest.approx(gave_up_s, abs=0.25)
