"""Avoidance parameters: one dataclass, units in every name, defaults read from C."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from bambi_fw._native import ffi, lib
from bambi_fw.errors import ConfigError, check


class Profile(str, enum.Enum):
    """Which behaviour the module implements."""

    #: consistent repulsion (direction and magnitude from one scan) + braking layer,
    #: MAVLink-spec ingest, distance filter, stale-data timeout
    SPEC = "spec"
    #: bug-compatible replay of the 2018 PX4 patch (seed-code.md §2)
    THESIS2018 = "thesis2018"
    #: the thesis's equations as printed (eq. 3.11 direction, eq. 3.12 magnitude), spec ingest
    EQ2018 = "eq2018"

    @property
    def c_value(self) -> int:
        return int({Profile.SPEC: lib.BF_PROFILE_SPEC, Profile.THESIS2018: lib.BF_PROFILE_THESIS2018,
                    Profile.EQ2018: lib.BF_PROFILE_EQ2018}[self])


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
        gain: K in |F| = K (R/d_f - 1), normalised thrust. Default 0: in spec the braking
            layer keeps the vehicle off obstacles, and a repulsion spring fed late, slow scans
            makes it weave between trees and hold in front of gates (README, "Choosing the
            spec settings"); the thesis text implies 1 and the original code hard-coded 0.5,
            which the thesis2018 profile always uses. Set it for eq2018.
        repulsion_range_m: spec: R, the range of the repulsion weights R/d - 1, m (0: the
            scan's max_distance, eq. 3.12 as printed; a shorter R keeps the push to close
            obstacles).
        filter_sample_rate_hz: rate of ingest calls seen by the distance filter, Hz.
        filter_cutoff_hz: 2nd-order Butterworth cutoff on the nearest distance, Hz; 0 = off.
        timeout_s: scan age after which the data is stale, s (PX4/ArduPilot: 0.5 s).
        fade_s: stale thrust fades linearly to zero over this time, s (0 = at once).
        tilt_max_rad: tilt limit of the saturation (MPC_TILTMAX_AIR), rad.
        thr_max: MPC_THR_MAX, normalised thrust.
        approach_gain: weight of the eq. 3.9 approach-speed term a = v0^2 / (2 d); 0 = off.
        hover_thrust: normalised hover thrust, converts m/s^2 into normalised thrust.
        d_keep_m: braking layer (spec): distance to keep from every obstacle, m (PX4 CP_DIST).
        delay_s: braking layer: sensor + tracking delay added to the scan age, s (PX4 CP_DELAY).
        gamma_per_s: braking layer: barrier rate gamma in dh/dt >= -gamma h towards
            obstacles, 1/s (at constant speed it keeps h >= v / gamma: lower is more margin).
        gamma_clear_per_s: braking layer: the same rate towards the sensor-range limit
            ("no obstacle" readings at max_distance, see brake_unseen), 1/s.
        brake_accel_frac: braking layer: share of the saturation's deceleration
            g min(tan(tilt_max), sqrt(thr_max^2 - hover^2) / hover) that it plans with.
        brake_unseen: braking layer: 1 = "no obstacle" readings constrain at max_distance
            (never fly faster than the sensor range allows stopping in); 0 = only obstacles.
        dist_tau_s: braking layer: time constant of the disturbance observer (the wind or
            drag acceleration the thrust does not explain, braked against), s; 0 = off.
        hold_s: braking layer: how long an element keeps its last obstacle reading when
            later scans miss it (a pole or lattice member between two rays), dead-reckoned
            with the closing speed (bambi/bf_brake.h, bf_brake_hold_t), s, [0, 5]; 0 = off.
        hold_travel_m: braking layer: a held reading goes once the vehicle has flown this far
            across the element's ray since it was seen (|v x u_j| x age; along the ray the
            count-down is exact), m, [0, 20].
    """

    profile: Profile | str = Profile.SPEC
    gain: float = float(_D.gain)
    repulsion_range_m: float = float(_D.repulsion_range_m)
    filter_sample_rate_hz: float = float(_D.filter_sample_rate_hz)
    filter_cutoff_hz: float = float(_D.filter_cutoff_hz)
    timeout_s: float = _D.timeout_us * 1e-6
    fade_s: float = _D.fade_us * 1e-6
    tilt_max_rad: float = float(_D.tilt_max_rad)
    thr_max: float = float(_D.thr_max)
    approach_gain: float = float(_D.approach_gain)
    hover_thrust: float = float(_D.hover_thrust)
    d_keep_m: float = float(_D.d_keep_m)
    delay_s: float = float(_D.delay_s)
    gamma_per_s: float = float(_D.gamma_per_s)
    gamma_clear_per_s: float = float(_D.gamma_clear_per_s)
    brake_accel_frac: float = float(_D.brake_accel_frac)
    brake_unseen: bool = bool(_D.brake_unseen)
    dist_tau_s: float = float(_D.dist_tau_s)
    hold_s: float = _D.hold_us * 1e-6
    hold_travel_m: float = float(_D.hold_travel_m)

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "profile", Profile(self.profile))
        except ValueError:
            raise ConfigError(
                f"profile: {self.profile!r} is not one of 'spec', 'eq2018', 'thesis2018'"
            ) from None
        if not isinstance(self.brake_unseen, (bool, np.bool_)) and self.brake_unseen not in (0, 1):
            raise ConfigError(f"brake_unseen: expected True/False, got {self.brake_unseen!r}")
        object.__setattr__(self, "brake_unseen", bool(self.brake_unseen))
        for f in fields(self):
            if f.name in ("profile", "brake_unseen"):
                continue
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ConfigError(f"{f.name}: expected a finite number, got {v!r}")
        for name in ("timeout_s", "fade_s"):
            if not 0.0 <= getattr(self, name) <= 4294.0:
                raise ConfigError(f"{name}: must be in [0, 4294] s")
        if not 0.0 <= self.hold_s <= lib.BF_AVOIDANCE_HOLD_MAX_US * 1e-6:
            raise ConfigError(f"hold_s: must be in [0, {lib.BF_AVOIDANCE_HOLD_MAX_US * 1e-6:g}] s "
                              f"(0 = off), got {self.hold_s!r}")
        if not 0.0 <= self.hold_travel_m <= lib.BF_AVOIDANCE_HOLD_MAX_TRAVEL_M:
            raise ConfigError(f"hold_travel_m: must be in [0, {lib.BF_AVOIDANCE_HOLD_MAX_TRAVEL_M:g}] m, "
                              f"got {self.hold_travel_m!r}")
        check(lib.bf_avoidance_config_check(self.to_c()))

    def to_c(self) -> Any:
        """A freshly allocated ``bf_avoidance_config_t *``."""
        cfg = ffi.new("bf_avoidance_config_t *")
        cfg.profile = Profile(self.profile).c_value
        cfg.gain = self.gain
        cfg.repulsion_range_m = self.repulsion_range_m
        cfg.filter_sample_rate_hz = self.filter_sample_rate_hz
        cfg.filter_cutoff_hz = self.filter_cutoff_hz
        cfg.timeout_us = int(round(self.timeout_s * 1e6))
        cfg.fade_us = int(round(self.fade_s * 1e6))
        cfg.tilt_max_rad = self.tilt_max_rad
        cfg.thr_max = self.thr_max
        cfg.approach_gain = self.approach_gain
        cfg.hover_thrust = self.hover_thrust
        cfg.d_keep_m = self.d_keep_m
        cfg.delay_s = self.delay_s
        cfg.gamma_per_s = self.gamma_per_s
        cfg.gamma_clear_per_s = self.gamma_clear_per_s
        cfg.brake_accel_frac = self.brake_accel_frac
        cfg.brake_unseen = 1 if self.brake_unseen else 0
        cfg.dist_tau_s = self.dist_tau_s
        cfg.hold_us = int(round(self.hold_s * 1e6))
        cfg.hold_travel_m = self.hold_travel_m
        return cfg

    @property
    def brake_accel_m_s2(self) -> float:
        """a_brake the braking layer plans with, m/s^2 (bf_brake_accel_m_s2, float32)."""
        tan_tilt = math.tan(self.tilt_max_rad)
        return float(lib.bf_brake_accel_m_s2(tan_tilt, self.thr_max, self.hover_thrust,
                                             self.brake_accel_frac))
