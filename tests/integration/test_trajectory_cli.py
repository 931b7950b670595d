"""CLI: plan -> trajectory on the sample field, JSON output, plots, errors; timing budget."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

from bambi_fw.cli import main
from bambi_fw.coverage import Camera, load_sample_field, plan_coverage, sample_home_lat_lon_deg
from bambi_fw.trajectory import generate_feasible, generate_thesis, read_csv

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_plan_then_both_generators(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "path.geojson"
    assert main(["plan", "sample", "--altitude", "40", "--hfov", "45", "--vfov", "37",
                 "--overlap", "0.2", "--out", str(out), "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["coverage_share"] > 0.99 and plan["n_lanes"] >= 5
    assert (tmp_path / "path.png").read_bytes()[:8] == PNG_MAGIC
    for gen in ("thesis", "feasible"):
        csv = tmp_path / f"traj_{gen}.csv"
        assert main(["trajectory", str(out), "--generator", gen, "--speed", "4",
                     "--out", str(csv), "--json"]) == 0
        info = json.loads(capsys.readouterr().out)
        assert (tmp_path / f"traj_{gen}.png").read_bytes()[:8] == PNG_MAGIC
        back = read_csv(csv)
        assert len(back) == info["samples"]
        assert info["duration_s"] == pytest.approx(back.t_s[-1])
        if gen == "feasible":
            assert info["max_acc_m_s2"] <= 3.0 and info["max_jerk_m_s3"] <= 4.0
        else:
            assert info["max_acc_m_s2"] > 3.0  # constant speed through polyline corners


def _exit_code(argv: list[str]) -> int:
    """main()'s status; a bad command line ends in argparse's SystemExit(2)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def test_cli_errors_name_the_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _exit_code(["plan", "sample", "--overlap", "1.5", "--out", str(tmp_path / "p.geojson")]) == 2
    assert "overlap" in capsys.readouterr().err
    assert main(["plan", "sample", "--altitude", "0.001", "--out", str(tmp_path / "p.geojson")]) == 2
    assert "beyond the limits" in capsys.readouterr().err
    out = tmp_path / "p.geojson"
    assert main(["plan", "sample", "--out", str(out), "--no-plot"]) == 0
    capsys.readouterr()
    assert _exit_code(["trajectory", str(out), "--speed", "-1", "--out", str(tmp_path / "t.csv")]) == 2
    assert "--speed" in capsys.readouterr().err
    assert _exit_code(["trajectory", str(tmp_path / "missing.geojson"), "--out", str(tmp_path / "t.csv")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_sample_field_generation_is_fast_enough_for_a_simulator() -> None:
    path = plan_coverage(load_sample_field(), Camera(40.0), origin=sample_home_lat_lon_deg())
    t0 = time.perf_counter()
    thesis = generate_thesis(path.waypoints_ned, 4.0)
    feasible = generate_feasible(path.waypoints_ned, 4.0, 3.0, 4.0)
    elapsed = time.perf_counter() - t0
    assert elapsed < 3.0
    # Both fly the same field: durations within 10 % of each other, same end point.
    assert abs(feasible.duration_s - thesis.duration_s) < 0.1 * thesis.duration_s
    np.testing.assert_allclose(feasible.pos_ned[-1], thesis.pos_ned[-1], atol=1e-6)


def test_plan_cli_with_parcels_no_fly_obstacle_sorties_and_missions(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from importlib import resources

    data = resources.files("bambi_fw.data")
    out = tmp_path / "ex.geojson"
    with resources.as_file(data / "example_parcels.geojson") as field, resources.as_file(data / "example_barn.geojson") as barn:
        assert main(["plan", str(field), "--origin", "46.452895,11.49092,1445", "--exclude", str(barn),
                     "--obstacle", "46.45469378,11.49261175,2", "--camera", "flir-640-19", "--altitude", "50",
                     "--turn", "corner", "--max-flight-min", "8", "--mission-out", str(tmp_path / "m"),
                     "--out", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert len(info["coverage_per_parcel"]) == 2 and min(info["coverage_per_parcel"].values()) > 0.99
    assert any("Point ignored" in n for n in info["notes"])
    assert len(info["sorties"]) >= 2 and all(s["est_duration_min"] <= 8.0 for s in info["sorties"])
    assert len(info["mission_files"]) == 2 * len(info["sorties"])
    assert all(Path(f).exists() for f in info["mission_files"])
    assert (tmp_path / "ex.png").read_bytes()[:8] == PNG_MAGIC
    csv = tmp_path / "t.csv"
    assert main(["trajectory", str(out), "--speed", "5", "--out", str(csv), "--no-plot", "--json"]) == 0
    t = json.loads(capsys.readouterr().out)
    assert t["coverage"]["share"] > 0.99 and set(t["coverage"]["per_parcel"]) == set(info["coverage_per_parcel"])
    assert len(csv.read_text().splitlines()[0].split(";")) == 12
    assert t["max_yaw_rate_deg_s"] <= 60.0 + 1e-6
