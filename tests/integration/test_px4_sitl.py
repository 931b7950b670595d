"""Real PX4 in the loop: the avoidance patch built into PX4 SITL (SIH), at smoke size.

GIVEN the patched px4_sitl_bambi (`make px4-sitl`; `make test` builds it when the PX4 sources are
available and then requires these tests to run; without sources they skip saying how to get them)
WHEN the module's compile flags are read, the house is approached at 5 m/s in OFFBOARD with the
patch off and on (lidar bridge in the loop), MAVSDK flies, and the companion flies a small mission
THEN the module objects are the project's own files under IEEE flags; without the patch the vehicle
goes through the wall and with it stays off; every logged cycle of PX4's ULog replays bit for bit
through the host build (and a flipped bit in the log is caught); MAVSDK's arm/takeoff/offboard/
mission/RTL/land sequence completes; the unchanged companion completes the mission on PX4.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from bambi_fw.px4 import HOW_TO_GET, built_binary, sources_available
from bambi_fw.px4.build import ROOT, default_config

# PX4 runs in its own lockstep with SIH (PX4_SIM_SPEED_FACTOR), and every figure asserted here is
# in PX4 time or a count; the waits bound a hang only, so a failure is a failure (no reruns).


def _require_px4() -> None:
    if built_binary() is None:
        msg = "patched PX4 SITL not built: run `make px4-sitl`" if sources_available() else HOW_TO_GET
        if os.environ.get("BAMBI_PX4_REQUIRED") == "1":
            pytest.fail(msg)
        pytest.skip(msg)


@pytest.fixture(scope="module")
def house(tmp_path_factory: pytest.TempPathFactory) -> dict:
    _require_px4()
    from bambi_fw.px4.house import HouseConfig, run_all

    return run_all(HouseConfig(out=tmp_path_factory.mktemp("house"), speed=4.0), ["patch off", "spec defaults"])


def test_module_objects_are_native_src_with_ieee_flags() -> None:
    _require_px4()
    cc = json.loads((default_config().build_dir / "compile_commands.json").read_text())
    mine = [e for e in cc if "/bambi_avoidance.dir/" in e.get("output", e["command"])]
    srcs = sorted(Path(e["file"]).resolve() for e in mine)
    assert srcs == sorted(p.resolve() for p in (ROOT / "native/src").glob("*.c"))
    for e in mine:
        args = e["command"].split()
        # PX4's value-changing options are on the line, and the module's overrides come after them
        for px4_flag, ours in (("-freciprocal-math", "-fno-reciprocal-math"), ("-fno-signed-zeros", "-fsigned-zeros"),
                               ("-fno-trapping-math", "-ftrapping-math")):
            assert args.index(ours) > args.index(px4_flag)
        assert "-ffp-contract=off" in args and "-Werror" in args


def _case(house: dict, name: str) -> dict:
    return next(r for r in house["results"] if r["case"] == name)


def test_house_patch_off_hits_the_wall_patch_on_stays_off(house: dict) -> None:
    off, on = _case(house, "patch off"), _case(house, "spec defaults")
    assert off["bridge_covered_flight"] and on["bridge_covered_flight"], "lidar bridge ended before the flight"
    assert off["min_clearance_m"] < 0.38 and off["outcome"].startswith("collision")
    # spec keeps BF_D_KEEP = 1 m minus the braking overshoot: well clear of the 0.38 m radius
    assert on["min_clearance_m"] > 0.6 and not on["outcome"].startswith("collision")
    assert on["outcome"] != off["outcome"]
    # the lidar saw the house in both flights
    assert off["min_measured_distance_m"] is not None and on["min_measured_distance_m"] < 6.0


def test_inflight_cycles_replay_bit_exact(house: dict) -> None:
    rp = _case(house, "spec defaults")["replay"]
    assert rp["replayed"] > 1000 and rp["ingests"] > 100 and rp["modified_cycles"] > 100
    assert rp["mismatches"] == 0, rp["first_mismatch"]
    assert rp["cycle_gaps"] == 0


def test_replay_catches_a_flipped_bit(house: dict) -> None:
    from bambi_fw.px4.replay import load_cycles, replay

    path = Path(_case(house, "spec defaults")["ulog"])
    d = load_cycles(path)
    k = int(np.nonzero(np.abs(d["thrust_sp[0]"] - d["desired_thrust[0]"]) > 1e-3)[0][10])  # the module acted
    bad = {n: v.copy() for n, v in d.items()}
    bits = bad["thrust_sp[0]"].astype(np.float32).view(np.uint32)
    bits[k] ^= 1  # one ulp in the logged result of one cycle
    bad["thrust_sp[0]"] = bits.view(np.float32)
    r = replay(path, data=bad)
    assert r.mismatches == 1 and r.first_mismatch["cycle"] == int(d["cycle"][k])
    assert list(r.first_mismatch["fields"]) == ["thrust_sp"]


def test_lidar_bridge_rate_and_latency_measured(house: dict) -> None:
    br = _case(house, "spec defaults")["bridge"]
    assert br["scan_rate_px4_hz"] == pytest.approx(20.0, rel=0.05)  # the RPLidar preset's 20 Hz, PX4 time
    lat = br["latency_wall_ms"]
    assert 0.0 < lat["p50"] <= lat["p95"] <= lat["max"]


def test_mavsdk_flies_px4(tmp_path: Path) -> None:
    _require_px4()
    pytest.importorskip("mavsdk")
    from bambi_fw.px4.mavsdk_flight import fly

    r = fly(tmp_path, speed=4.0)
    assert r["ok"], r.get("error")
    steps = [s["step"] for s in r["steps"]]
    assert steps == ["connected", "healthy", "armed", "takeoff", "offboard", "offboard_square", "mission_uploaded",
                     "mission_finished", "rtl", "landed_disarmed"]
    assert r["steps"][-1]["dist_from_home_m"] < 2.0


def test_unchanged_companion_flies_small_mission_on_px4(tmp_path: Path) -> None:
    _require_px4()
    from bambi_fw.gcs import TriggerParams
    from bambi_fw.gcs.mission import MissionConfig, fly_mission
    from tests.integration.test_mission import EXPECTED, small_field

    cfg = MissionConfig(out=tmp_path, speed=4.0, world="house", field_path=small_field(tmp_path / "field.geojson"),
                        trigger=TriggerParams(takeoff_alt_m=10.0, ortho_lat_deg=46.452895, ortho_lon_deg=11.4912,
                                              ortho_alt_amsl_m=1455.0, scan_alt_m=10.0),
                        timeout_s=400.0, backend="px4")
    s = fly_mission(cfg)
    assert s["ack_result"] == 0
    assert [st for _, st in s["states"]] == EXPECTED
    assert s["completed"] and s["landed_disarmed"]
    assert s["tracking_wire"]["n"] > 100 and s["tracking_sitl_log"]["n"] > 100
    be = s["bit_exact"]
    assert be["replayed"] > 1000 and be["mismatches"] == 0, be["first_mismatch"]
    assert (tmp_path / "report.md").read_text().startswith("# Bambi mission")


def test_px4_run_prints_its_ports(tmp_path: Path) -> None:
    _require_px4()
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "bambi_fw", "px4", "run", "--speed", "4", "--duration", "3",
                        "--workdir", str(tmp_path / "run"), "--json"], capture_output=True, text=True, timeout=700)
    assert r.returncode == 0, r.stderr[-2000:]
    first, last = (json.loads(x) for x in (r.stdout.splitlines()[0], r.stdout.splitlines()[-1]))
    assert first["ports"]["offboard_url"] == "udpin:127.0.0.1:14540"
    assert first["ports"]["gcs_url"] == "udpin:127.0.0.1:14550"
    assert first["lidar_bridge_link"]["remote"] == 14591
    assert last["ulogs"] and Path(last["ulogs"][0]).stat().st_size > 0
