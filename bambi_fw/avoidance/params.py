"""Avoidance parameters: one dataclass, units in every name, defaults read from C."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, fields
from typing import Any

from bambi_fw._native import ffi, lib
from bambi_fw.errors import ConfigError, check


class Profile(str, enum.Enum):
    """Which behaviour the module implements."""

    #: MAVLink-spec ingest, float weights, distance filter, stale-data timeout
    SPEC = "spec"
    #: bug-compatible replay of the 2018 PX4 patch (seed-code.md §2)
    THESIS2018 = "thesis2018"

    @property
    def c_value(self) -> int:
        return int(lib.BF_PROFILE_SPEC if self is Profile.SPEC else lib.BF_PROFILE_THESIS2018)


def _c_defaults() -> Any:
    cfg = ffi.new("bf_avoidance_config_t *")
    check(lib.bf_avoidance_config_default(cfg))
    return cfg


_D = _c_defaults()


@dataclass(frozen=True)
class AvoidanceParams:
    """Parameters of the avoidance module (defaults are the C defaults).

    Attributes:
        profile: "spec" or "thesis2018".
        gain: K in |F| = K (Dmax/d_f - 1), normalised thrust (thesis text: 1; the original
            code hard-coded 0.5, which the thesis2018 profile always uses).
        filter_sample_rate_hz: rate of ingest calls seen by the distance filter, Hz.
        filter_cutoff_hz: 2nd-order Butterworth cutoff on the nearest distance, Hz; 0 = off.
        timeout_s: scan age after which the data is stale, s (PX4/ArduPilot: 0.5 s).
        fade_s: stale thrust fades linearly to zero over this time, s (0 = at once).
        tilt_max_rad: tilt limit of the saturation (MPC_TILTMAX_AIR), rad.
        thr_max: MPC_THR_MAX, normalised thrust.
        approach_gain: weight of the eq. 3.9 approach-speed term a = v0^2 / (2 d); 0 = off.
        hover_thrust: normalised hover thrust, converts m/s^2 into normalised thrust.
    """

    profile: Profile | str = Profile.SPEC
    gain: float = float(_D.gain)
    filter_sample_rate_hz: float = float(_D.filter_sample_rate_hz)
    filter_cutoff_hz: float = float(_D.filter_cutoff_hz)
    timeout_s: float = _D.timeout_us * 1e-6
    fade_s: float = _D.fade_us * 1e-6
    tilt_max_rad: float = float(_D.tilt_max_rad)
    thr_max: float = float(_D.thr_max)
    approach_gain: float = float(_D.approach_gain)
    hover_thrust: float = float(_D.hover_thrust)

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "profile", Profile(self.profile))
        except ValueError:
            raise ConfigError(
                f"profile: {self.profile!r} is not one of 'spec', 'thesis2018'"
            ) from None
        for f in fields(self):
            if f.name == "profile":
                continue
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"{f.name}: expected a finite number, got {v!r}")
        for name in ("timeout_s", "fade_s"):
            if not 0.0 <= getattr(self, name) <= 4294.0:
                raise ConfigError(f"{name}: must be in [0, 4294] s")
        check(lib.bf_avoidance_config_check(self.to_c()))

    def to_c(self) -> Any:
        """A freshly allocated ``bf_avoidance_config_t *``."""
        cfg = ffi.new("bf_avoidance_config_t *")
        cfg.profile = Profile(self.profile).c_value
        cfg.gain = self.gain
        cfg.filter_sample_rate_hz = self.filter_sample_rate_hz
        cfg.filter_cutoff_hz = self.filter_cutoff_hz
        cfg.timeout_us = int(round(self.timeout_s * 1e6))
        cfg.fade_us = int(round(self.fade_s * 1e6))
        cfg.tilt_max_rad = self.tilt_max_rad
        cfg.thr_max = self.thr_max
        cfg.approach_gain = self.approach_gain
        cfg.hover_thrust = self.hover_thrust
        return cfg
