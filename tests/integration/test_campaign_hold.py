"""The braking layer's hold in the loop: lattice-tower encounters of the v5 full space
(seed 2026) in which the vehicle, stopped short of the tower, drifts until a leg falls
between two of the lidar's rays. Without the hold the layer forgets the leg and flies
into a member it never saw; with it (the defaults: 1 s, 0.5 m) the vehicle stays off."""

from __future__ import annotations

import pytest

from bambi_fw.campaign.encounter import run_one
from bambi_fw.sim.profiles import PROFILE_SETTINGS


@pytest.mark.parametrize("index", [78, 102, 231, 265])
def test_a_lattice_tower_seen_in_flickers_is_not_hit_with_the_hold(index, monkeypatch) -> None:
    held = run_one(2026, index, "spec")
    assert held["obstacle"] == "lattice"
    assert not held["collision"] and held["min_gap_m"] > 0
    monkeypatch.setitem(PROFILE_SETTINGS["spec"], "hold_s", 0.0)
    forgotten = run_one(2026, index, "spec")
    assert forgotten["collision"]
