"""The trajectory container shared by every generator."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bambi_fw.trajectory.errors import TrajectoryInputError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """A time series of setpoints in local NED, sampled at ``rate_hz``.

    Attributes:
        t_s: (N,) sample times, seconds from the first setpoint.
        pos_ned: (N, 3) position, metres, NED.
        vel_ned: (N, 3) velocity, m/s, NED; the derivative of ``pos_ned``.
        acc_ned: (N, 3) kinematic acceleration, m/s^2, NED; the derivative of ``vel_ned``.
        yaw_rad: (N,) NED yaw, radians clockwise from north, wrapped to (-pi, pi].
        yaw_rate_rad_s: (N,) NED yaw rate, rad/s (clockwise positive).
        rate_hz: setpoint rate, Hz.
        jerk_ned: (N, 3) jerk, m/s^3, NED; the derivative of ``acc_ned``.
        acc_ff_ned: (N, 3) acceleration feed-forward to send, m/s^2, NED: ``acc_ned`` plus any
            drag compensation the generator added.
        generator: which generator made it ("thesis", "thesis-quirks", "feasible").
        info: generator-specific numbers (limits used, sample spacing, ...).
    """

    t_s: FloatArray
    pos_ned: FloatArray
    vel_ned: FloatArray
    acc_ned: FloatArray
    yaw_rad: FloatArray
    yaw_rate_rad_s: FloatArray
    rate_hz: float
    jerk_ned: FloatArray
    acc_ff_ned: FloatArray
    generator: str = ""
    info: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        n = len(self.t_s)
        for name in ("pos_ned", "vel_ned", "acc_ned", "jerk_ned", "acc_ff_ned"):
            if getattr(self, name).shape != (n, 3):
                raise TrajectoryInputError(f"Trajectory.{name} must have shape ({n}, 3)")
        for name in ("yaw_rad", "yaw_rate_rad_s"):
            if getattr(self, name).shape != (n,):
                raise TrajectoryInputError(f"Trajectory.{name} must have shape ({n},)")

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last setpoint, seconds."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) else 0.0

    @property
    def max_speed_m_s(self) -> float:
        """Largest |vel_ned| over the samples, m/s."""
        return _max_norm(self.vel_ned)

    @property
    def max_horizontal_speed_m_s(self) -> float:
        """Largest horizontal speed over the samples, m/s."""
        return _max_norm(self.vel_ned[:, :2])

    @property
    def max_acc_m_s2(self) -> float:
        """Largest |acc_ned| over the samples, m/s^2."""
        return _max_norm(self.acc_ned)

    @property
    def max_jerk_m_s3(self) -> float:
        """Largest |jerk_ned| over the samples, m/s^3."""
        return _max_norm(self.jerk_ned)

    @property
    def length_m(self) -> float:
        """Length of the sampled polyline, metres."""
        return float(np.sum(np.linalg.norm(np.diff(self.pos_ned, axis=0), axis=1)))

    def summary(self) -> dict[str, float | int | str]:
        """The reached maxima and duration, for reports and ``--json``."""
        return {
            "generator": self.generator,
            "rate_hz": self.rate_hz,
            "samples": len(self),
            "duration_s": self.duration_s,
            "length_m": self.length_m,
            "max_speed_m_s": self.max_speed_m_s,
            "max_acc_m_s2": self.max_acc_m_s2,
            "max_jerk_m_s3": self.max_jerk_m_s3,
        }


def _max_norm(a: FloatArray) -> float:
    return float(np.max(np.linalg.norm(a, axis=1))) if len(a) else 0.0


class TrajectoryGenerator(Protocol):
    """Plug-in contract: a NED polyline in, a sampled NED trajectory out."""

    def __call__(self, path_ned: ArrayLike, *args: Any, **kwargs: Any) -> Trajectory: ...


def check_path(path_ned: ArrayLike, name: str = "path_ned") -> FloatArray:
    """Validate an (N, 3) NED polyline and drop consecutive duplicate points."""
    p = np.asarray(path_ned, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise TrajectoryInputError(f"{name} must have shape (N, 3) in NED metres, got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise TrajectoryInputError(f"{name} contains NaN or inf; pass finite NED coordinates")
    if len(p) == 0:
        raise TrajectoryInputError(f"{name} is empty; pass at least two distinct points")
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9
    p = p[keep]
    if len(p) < 2:
        raise TrajectoryInputError(f"{name} has fewer than two distinct points; nothing to fly")
    return p


def check_positive(name: str, value: float) -> float:
    """A finite, strictly positive number, or a TrajectoryInputError naming ``name``."""
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise TrajectoryInputError(f"{name}={value!r} must be a finite number > 0")
    return v


def yaw_from_velocity(
    vel_ned: FloatArray, acc_ned: FloatArray, hold_below_m_s: float = 1e-6
) -> tuple[FloatArray, FloatArray]:
    """Yaw = direction of horizontal travel and its exact rate; yaw is held where nearly stopped.

    Returns:
        (yaw_rad, yaw_rate_rad_s), NED.
    """
    vn, ve = vel_ned[:, 0], vel_ned[:, 1]
    an, ae = acc_ned[:, 0], acc_ned[:, 1]
    sp2 = vn * vn + ve * ve
    moving = sp2 > hold_below_m_s**2
    yaw = np.arctan2(ve, vn)
    # Hold the last heading while stopped instead of snapping to north (the original snapped east).
    idx = np.where(moving, np.arange(len(yaw)), 0)
    np.maximum.accumulate(idx, out=idx)
    first = int(np.argmax(moving)) if np.any(moving) else 0
    idx = np.where(np.arange(len(yaw)) < first, first, idx)
    yaw = yaw[idx] if np.any(moving) else np.zeros_like(yaw)
    rate = np.where(moving, (vn * ae - ve * an) / np.where(moving, sp2, 1.0), 0.0)
    return yaw, rate
