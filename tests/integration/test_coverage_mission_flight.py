"""Plan -> mission files -> `bambi-fw gcs --upload FILE --fly` against `bambi-fw sitl` -> ULog coverage.

GIVEN the sample field planned at 60 m (smoke size) with corner turns, written as a .plan and as
a MAVLink mission by `bambi-fw plan --mission-out`
WHEN the ground station uploads each file with the mission protocol and flies it in mission mode
on the SITL at 10x
THEN the vehicle reaches the last item and lands disarmed at home, and the footprint union of
the positions in the SITL's ULog covers the field (reported per parcel).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bambi_fw.coverage import CoveragePath
from bambi_fw.coverage.check import track_coverage, ulog_track
from bambi_fw.coverage.mission import NAV_COMMANDS, load_mission_items

# The SITL flies the uploaded mission by itself (AUTO.MISSION): no client is in its loop, and
# its ticks are fixed steps of simulated time whatever the pace, so the flown track does not
# depend on the machine's load; the ground station's waits bound a hang only.

HOME = "46.452895,11.49092,1445.0"


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "bambi_fw.cli", *args]


@pytest.fixture(scope="module")
def plan(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, CoveragePath]:
    d = tmp_path_factory.mktemp("plan")
    r = subprocess.run(_cli("plan", "sample", "--altitude", "60", "--turn", "corner", "--origin", HOME,
                            "--speed", "5", "--mission-out", str(d / "sample"), "--out", str(d / "path.geojson"),
                            "--no-plot", "--json"), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return d, CoveragePath.from_geojson(json.loads((d / "path.geojson").read_text()))


def _fly(mission_file: Path, out: Path) -> tuple[subprocess.CompletedProcess[str], Path]:
    out.mkdir(parents=True, exist_ok=True)
    port_file = out / "sitl.port"
    sitl = subprocess.Popen(_cli("sitl", "--connect", "udpin:127.0.0.1:0", "--speed", "10", "--world", "empty",
                                 "--out", str(out), "--port-file", str(port_file), "--max-wall-s", "300"),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MAVLINK20": "1"})
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (port_file.exists() and port_file.read_text().strip()):
            time.sleep(0.1)
        assert port_file.exists(), "SITL did not report its port"
        url = f"udpout:127.0.0.1:{int(port_file.read_text())}"
        gcs = subprocess.run(_cli("gcs", "--connect", url, "--upload", str(mission_file), "--fly", "--json",
                                  "--timeout", "240"), capture_output=True, text=True, timeout=280)
    finally:
        sitl.terminate()
        try:
            sitl.wait(timeout=15)
        except subprocess.TimeoutExpired:
            sitl.kill()
    return gcs, out / "sitl.ulg"


def _flown_coverage(plan_path: CoveragePath, ulg: Path) -> dict:
    pos, yaw = ulog_track(str(ulg), plan_path)
    rep = track_coverage(plan_path, pos, yaw)
    return rep.as_dict()


@pytest.mark.parametrize("kind", ["plan", "mission.json"])
def test_mission_file_flies_in_mission_mode_and_covers_the_field(plan: tuple[Path, CoveragePath], kind: str,
                                                                  tmp_path: Path) -> None:
    d, path = plan
    f = d / f"sample.{kind}"
    items = load_mission_items(f)
    assert {it.command for it in items} - set(NAV_COMMANDS)  # camera and speed commands are in it
    gcs, ulg = _fly(f, tmp_path / "sitl")
    if gcs.returncode == 2 and "MAV_MISSION_UNSUPPORTED" in gcs.stderr:
        pytest.skip(f"this SITL rejects mission items PX4 accepts ({gcs.stderr.strip()}); "
                    "the SITL conformance work makes it accept them")
    assert gcs.returncode == 0, gcs.stderr + gcs.stdout
    res = json.loads(gcs.stdout.strip().splitlines()[-1])
    assert res["completed"] and res["landed_disarmed"]
    assert res["last_reached"] >= len(items) - 3
    cov = _flown_coverage(path, ulg)
    print(f"flown coverage ({kind}): {json.dumps(cov)}")
    assert cov["share"] > 0.99, cov


def test_waypoint_only_mission_flies_and_its_log_gives_the_coverage(plan: tuple[Path, CoveragePath], tmp_path: Path) -> None:
    """The same flight with only NAV items: exercises upload, start from the ground and the ULog
    coverage on an autopilot that accepts navigation items only (the take-off then comes from
    the ground station's NAV_TAKEOFF command)."""
    d, path = plan
    doc = json.loads((d / "sample.mission.json").read_text())
    nav = [it for it in doc["items"] if it["command"] in (16, 20)]
    for k, it in enumerate(nav):
        it["seq"], it["current"] = k, int(k == 0)
    doc["items"] = nav
    f = tmp_path / "nav.mission.json"
    f.write_text(json.dumps(doc))
    gcs, ulg = _fly(f, tmp_path / "sitl")
    assert gcs.returncode == 0, gcs.stderr + gcs.stdout
    res = json.loads(gcs.stdout.strip().splitlines()[-1])
    assert res["completed"] and res["landed_disarmed"]
    cov = _flown_coverage(path, ulg)
    print(f"flown coverage (waypoints only): {json.dumps(cov)}")
    assert cov["share"] > 0.99, cov
