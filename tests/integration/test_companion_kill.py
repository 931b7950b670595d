"""kill -9 of the real companion process under its supervisor.

GIVEN the SITL (in this process, lockstep with the companion, at most 8x), the companion as ``bambi-fw companion`` (supervised,
the default) and the scripted ground station
WHEN the companion process is killed with SIGKILL in a given state (by its own fault
injection, so the state is exact) or by this test at a random moment of the flight
THEN the supervisor starts a new companion, which finds the vehicle armed or in the air,
holds, returns and lands it, and tells the ground station (restart notice, FAILSAFE_*
states); the vehicle ends landed and disarmed and never above the ceiling.

make test runs a few states (smoke); ``make fault-injection`` runs every state
(BAMBI_KILL_ALL=1). The lock-step suite (test_companion_supervision.py) covers every state
in one process.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from bambi_fw.gcs.station import GcsResult, run_ground_station
from bambi_fw.mavlink.sitl import Sitl, SitlConfig

from ..lockstep import FAST_PARAMS, GOOD, small_field

SPEED = 8.0
SMOKE = ["TAKING_OFF", "COVERAGE_FLIGHT"]
ALL = ["ARMING", "TAKING_OFF", "CHANGING_TO_AUTO_MODE", "STARTING_PHOTO_MISSION", "REACHING_MISSION_START_POINT",
       "TAKING_ORTHO_PHOTO", "GENERATING_BOUNDARY", "COVERAGE_PATH_PLANNING", "GENERATING_TRAJECTORY",
       "COVERAGE_FLIGHT", "LANDING", "FC_PUBLISHING_FIRST_POINTS", "FC_WAITING_FOR_MODE_CHANGE", "FC_FLYING"]
STATES = ALL if os.environ.get("BAMBI_KILL_ALL") else SMOKE


def _children(pid: int) -> list[int]:
    try:
        return [int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def fly(tmp: Path, inject: str | None = None, kill_at_sim_s: float | None = None,
        timeout_s: float = 300.0) -> tuple[GcsResult, dict[str, Any], Sitl, float]:
    """Fly the mission; the SITL waits for the companion at every step (lockstep), and for a
    dead one the lockstep timeout (2 s wall), then runs on until the new one answers.
    ``kill_at_sim_s``: SIGKILL the companion at this simulated time. ``timeout_s``: wall."""
    field = small_field(tmp / "field.geojson")
    sitl = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=SPEED, world="empty", params=FAST_PARAMS,
                           max_wall_s=timeout_s + 20, lockstep=True))
    max_alt = [0.0]
    sitl.start()
    args = [sys.executable, "-m", "bambi_fw", "companion", "--connect", sitl.url, "--field", str(field),
            "--max-wall-s", str(timeout_s), "--json", "--lockstep"]
    if inject:
        args += ["--inject-fault", inject]
    comp = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    res_box: list[GcsResult] = []
    gcs = threading.Thread(target=lambda: res_box.append(run_ground_station(sitl.url, GOOD, timeout_s=timeout_s)),
                           daemon=True)
    gcs.start()
    t0 = time.monotonic()
    killed = False
    try:
        while gcs.is_alive() and time.monotonic() - t0 < timeout_s + 5:
            sim = sitl.sim
            if sim is not None:
                max_alt[0] = max(max_alt[0], -float(sim.state.pos_ned_m[2]))
            if kill_at_sim_s is not None and not killed and sitl.t_s >= kill_at_sim_s:
                kids = _children(comp.pid)
                if kids:
                    os.kill(kids[0], signal.SIGKILL)
                    killed = True
            time.sleep(0.005)
        gcs.join(timeout=5)
    finally:
        if comp.poll() is None:
            comp.send_signal(signal.SIGTERM)
        try:
            out, _ = comp.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            comp.kill()
            out, _ = comp.communicate()
        sitl.stop()
    status = {}
    for line in reversed((out or "").strip().splitlines()):
        try:
            status = json.loads(line)
            break
        except json.JSONDecodeError:
            continue
    assert res_box, "ground station did not finish"
    return res_box[0], status, sitl, max_alt[0]


def _check(res: GcsResult, status: dict[str, Any], sitl: Sitl, max_alt: float) -> None:
    assert res.ack_result == 0
    assert res.landed_disarmed and not sitl.armed and sitl.sim is None, "vehicle not landed and disarmed"
    assert max_alt <= 120.0
    sup = status["supervisor"]
    assert sup["restarts"] == 1 and "killed by SIGKILL" in sup["exits"][0][1] and not sup["gave_up"]
    assert any("restarted" in text for _, text in res.faults), res.faults


@pytest.mark.parametrize("state", STATES)
def test_kill9_in_state_ends_landed(tmp_path: Path, state: str) -> None:
    res, status, sitl, max_alt = fly(tmp_path, inject=f"kill:{state}")
    _check(res, status, sitl, max_alt)
    assert not res.completed
    # on the ground (ARMING) or already landing (LANDING: the autopilot may have landed and
    # disarmed before the new companion looked) there is nothing to hold
    if state not in ("ARMING", "LANDING"):
        assert res.failsafe, res.companion_heartbeats


def test_kill9_at_a_random_time_ends_landed(tmp_path: Path) -> None:
    rng = random.Random(int(os.environ.get("BAMBI_KILL_SEED", "16")))
    res, status, sitl, max_alt = fly(tmp_path, kill_at_sim_s=rng.uniform(24.0, 80.0))
    _check(res, status, sitl, max_alt)
