"""Scenarios end to end on shortened inputs, and the ``bambi-fw sim`` command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bambi_fw.cli import main as cli_main
from bambi_fw.sim.scenarios import tracking


def test_tracking_short_path(tmp_path: Path) -> None:
    # GIVEN the first 6 coverage waypoints (two lanes) WHEN flown three ways
    cfg = tracking.TrackingConfig(max_waypoints=6, settle_s=5.0)
    s = tracking.main(tmp_path, cfg)
    m = s["modes"]
    # THEN position-only lags about v / MPC_XY_P (4.2 m) on the lanes
    assert 3.8 < m["position-only"]["error_2d"]["mean_m"] < 4.7
    # the constant-speed corners cost the thesis generator metres; the feasible one stays close
    assert m["thesis-vel-ff"]["error_2d"]["max_m"] > 2.0
    assert m["feasible-acc-drag-ff"]["error_2d"]["max_m"] < 0.4
    assert m["feasible-acc-drag-ff"]["error_2d"]["mean_m"] < 0.15
    for f in ("summary.json", "report.md", "tracking_xy.png", "tracking_error_box.png"):
        assert (tmp_path / f).stat().st_size > 0
    assert "5.507" in (tmp_path / "report.md").read_text()  # thesis numbers alongside


def test_cli_tower_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = cli_main(["sim", "--scenario", "tower", "--out", str(tmp_path), "--json", "--no-progress"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert json.loads((tmp_path / "summary.json").read_text()) == s
    # the 2D scan misses most of the lattice: without the hold the vehicle flies into it; the
    # hold keeps the members it did return, and the solid box of the same footprint is seen
    c = s["cases"]
    assert c["lattice tower, hold off"]["exit_status"] == "COLLISION"
    assert c["lattice tower"]["exit_status"] == "RUNNING" and c["lattice tower"]["min_clearance_m"] > 0.38
    assert c["solid box, same footprint"]["exit_status"] == "RUNNING"
    assert "without the hold" in s["finding"]
    assert (tmp_path / "tower.png").stat().st_size > 0


def test_cli_rejects_unknown_scenario() -> None:
    with pytest.raises(SystemExit):
        cli_main(["sim", "--scenario", "loop", "--out", "x"])
