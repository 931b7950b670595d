"""McConfig and TriggerLimits refuse what a companion cannot fly, naming the field, and accept
every value of their documented ranges up to both ends (the ranges are the ones their error
messages state; each is checked at the end, just inside and just outside)."""

from __future__ import annotations

import math
from typing import Any

import pytest

from bambi_fw.companion.flight_controller import FcState
from bambi_fw.companion.mission_controller import McConfig, McState
from bambi_fw.companion.trigger import TriggerLimits
from bambi_fw.errors import BambiValueError

#: (field, lowest, highest accepted value)
RANGES = [
    ("speed_m_s", 0.1, 30.0), ("a_max_m_s2", 0.1, 20.0), ("j_max_m_s3", 0.1, 100.0),
    ("rate_hz", 1.0, 500.0), ("arm_interval_s", 0.1, 60.0), ("auto_mode_delay_s", 0.0, 60.0),
    ("obstacle_stale_s", 0.01, 60.0), ("low_return_leg_m", 0.0, 10000.0),
    ("failsafe_hold_s", 0.0, 600.0), ("failsafe_mode_timeout_s", 0.5, 600.0),
    ("failsafe_rtl_timeout_s", 1.0, 36000.0),
]


def _refused(match: str, **kw: Any) -> None:
    with pytest.raises(BambiValueError, match=match):
        McConfig(**kw)


@pytest.mark.parametrize("name,lo,hi", RANGES)
def test_every_range_holds_its_ends_and_refuses_beyond(name: str, lo: float, hi: float) -> None:
    for v in (lo, hi, (lo + hi) / 2):
        assert getattr(McConfig(**{name: v}), name) == v
    step = max(abs(hi), 1.0) * 1e-9
    for v in (lo - step, hi + step, math.nan, math.inf, -math.inf):
        _refused(rf"^{name}: must be a finite number in \[{lo:g}, {hi:g}\], got", **{name: v})


@pytest.mark.parametrize("name,lo,hi", RANGES)
@pytest.mark.parametrize("bad", [True, "4", None])
def test_a_range_refuses_what_is_not_a_number(name: str, lo: float, hi: float, bad: Any) -> None:
    _refused(rf"^{name}: must be a finite number", **{name: bad})


def test_an_integer_is_a_number() -> None:
    assert McConfig(speed_m_s=5).speed_m_s == 5


def test_max_arming_tries_is_an_integer_from_1_to_100() -> None:
    for n in (1, 100, 7):
        assert McConfig(max_arming_tries=n).max_arming_tries == n
    for bad in (0, 101, -1, 3.0, True, "5"):
        _refused(r"^max_arming_tries: must be an integer in \[1, 100\]", max_arming_tries=bad)


def test_turn_is_arc_or_corner() -> None:
    assert McConfig(turn="corner").turn == "corner"
    for bad in ("Arc", "", "round"):
        _refused(r"^turn: must be 'arc' or 'corner'", turn=bad)


def test_defaults_are_the_thesis_setpoint_rate_and_the_tracking_speed() -> None:
    # 50 Hz setpoints (the thesis), 4 m/s scanning speed (the tracking target)
    cfg = McConfig()
    assert (cfg.rate_hz, cfg.speed_m_s, cfg.turn, cfg.inject_fault) == (50.0, 4.0, "arc", None)


@pytest.mark.parametrize("spec", ["raise:INIT", "kill:COVERAGE_FLIGHT", "raise:FC_FLYING", "kill:FC_REACHED_HOME"])
def test_inject_fault_names_a_kind_and_a_state(spec: str) -> None:
    assert McConfig(inject_fault=spec).inject_fault == spec


@pytest.mark.parametrize("spec", ["raise", "raise:", "crash:INIT", "raise:FLYING", "raise:FC_INIT", "kill:init", ":INIT"])
def test_inject_fault_refuses_other_forms_listing_the_states(spec: str) -> None:
    with pytest.raises(BambiValueError, match=r"^inject_fault: expected raise:STATE or kill:STATE") as err:
        McConfig(inject_fault=spec)
    text = str(err.value)
    assert all(repr(s.value) in text for s in McState) and all(repr("FC_" + s.value) in text for s in FcState)
    assert text.endswith(f"got {spec!r}")


# ---- TriggerLimits -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ceiling_agl_m", "min_alt_agl_m", "max_range_m", "max_footprint_m"])
def test_each_limit_is_a_finite_number_above_0(name: str) -> None:
    small = 1e-6
    assert getattr(TriggerLimits(**{name: small} if name != "ceiling_agl_m" else {name: 2.0}), name) > 0
    for bad in (0.0, -1.0, math.nan, math.inf, True, "3", None):
        with pytest.raises(BambiValueError, match=rf"^{name}: must be a finite number > 0, got"):
            TriggerLimits(**{name: bad})


def test_the_lowest_altitude_must_be_below_the_ceiling() -> None:
    assert TriggerLimits(ceiling_agl_m=10.0, min_alt_agl_m=9.999).min_alt_agl_m == 9.999
    for low in (10.0, 10.5):
        with pytest.raises(BambiValueError, match=r"^min_alt_agl_m: must be below ceiling_agl_m \(10\), got"):
            TriggerLimits(ceiling_agl_m=10.0, min_alt_agl_m=low)
