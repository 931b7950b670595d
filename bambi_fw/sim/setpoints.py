"""OFFBOARD setpoints as PX4 receives them (SET_POSITION_TARGET_LOCAL_NED, MAV_FRAME_LOCAL_NED).

PX4 turns every ignored field into NaN ("not controlled") before PositionControl sees it;
we do the same, so a type_mask means exactly what it means on the wire.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bambi_fw.sim.errors import SimConfigError

# POSITION_TARGET_TYPEMASK ignore bits (common.xml)
IGNORE_PX, IGNORE_PY, IGNORE_PZ = 1, 2, 4
IGNORE_VX, IGNORE_VY, IGNORE_VZ = 8, 16, 32
IGNORE_AX, IGNORE_AY, IGNORE_AZ = 64, 128, 256
FORCE_SET = 512
IGNORE_YAW, IGNORE_YAW_RATE = 1024, 2048

#: position + yaw (the thesis without feed-forward)
MASK_POSITION = 2552
#: position + velocity feed-forward + yaw (the thesis generator, seed-code.md §3)
MASK_POSITION_VELOCITY = 2496
#: position + velocity + acceleration + yaw
MASK_POSITION_VELOCITY_ACCELERATION = 2048

F32 = NDArray[np.float32]


def _nan3() -> tuple[float, float, float]:
    return (math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class Setpoint:
    """One setpoint, NED. NaN components are not controlled (PX4 trajectory_setpoint)."""

    pos_ned_m: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    vel_ned_m_s: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    acc_ned_m_s2: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    yaw_rad: float = math.nan
    yaw_rate_rad_s: float = math.nan

    def __post_init__(self) -> None:
        for name in ("pos_ned_m", "vel_ned_m_s", "acc_ned_m_s2"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != 3 or any(math.isinf(x) for x in v):
                raise SimConfigError(f"Setpoint.{name}: expected 3 numbers (NaN = not controlled)")
            object.__setattr__(self, name, v)
        if not valid_axes(self.pos_ned_m, self.vel_ned_m_s, self.acc_ned_m_s2):
            raise SimConfigError(
                "Setpoint: PX4 rejects it; every axis needs a position, velocity or acceleration "
                "and north/east must be set together"
            )

    @classmethod
    def from_type_mask(cls, type_mask: int, pos_ned_m: ArrayLike = (0, 0, 0),
                       vel_ned_m_s: ArrayLike = (0, 0, 0), acc_ned_m_s2: ArrayLike = (0, 0, 0),
                       yaw_rad: float = 0.0, yaw_rate_rad_s: float = 0.0) -> "Setpoint":
        """Apply PX4's mavlink_receiver rule: each ignore bit makes its field NaN."""
        if not isinstance(type_mask, int) or not 0 <= type_mask <= 0xFFFF:
            raise SimConfigError(f"type_mask: expected a uint16, got {type_mask!r}")
        if type_mask & FORCE_SET and (type_mask & (IGNORE_AX | IGNORE_AY | IGNORE_AZ)) != (
            IGNORE_AX | IGNORE_AY | IGNORE_AZ
        ):
            raise SimConfigError("type_mask: FORCE_SET with acceleration is rejected by PX4")
        p, v, a = (np.asarray(x, dtype=float).reshape(3).copy() for x in (pos_ned_m, vel_ned_m_s, acc_ned_m_s2))
        for i, bit in enumerate((IGNORE_PX, IGNORE_PY, IGNORE_PZ)):
            if type_mask & bit:
                p[i] = math.nan
        for i, bit in enumerate((IGNORE_VX, IGNORE_VY, IGNORE_VZ)):
            if type_mask & bit:
                v[i] = math.nan
        for i, bit in enumerate((IGNORE_AX, IGNORE_AY, IGNORE_AZ)):
            if type_mask & bit:
                a[i] = math.nan
        return cls(tuple(p), tuple(v), tuple(a),  # type: ignore[arg-type]
                   math.nan if type_mask & IGNORE_YAW else float(yaw_rad),
                   math.nan if type_mask & IGNORE_YAW_RATE else float(yaw_rate_rad_s))

    def to_c(self, ffi: Any) -> Any:
        c = ffi.new("bf_sim_setpoint_t *")
        c.pos_ned_m = list(self.pos_ned_m)
        c.vel_ned_m_s = list(self.vel_ned_m_s)
        c.acc_ned_m_s2 = list(self.acc_ned_m_s2)
        c.yaw_rad = self.yaw_rad
        c.yaw_rate_rad_s = self.yaw_rate_rad_s
        return c


def valid_axes(p: Any, v: Any, a: Any) -> bool:
    """PositionControl::_inputValid for one setpoint (or row-wise for (N, 3) arrays)."""
    p, v, a = (np.isfinite(np.asarray(x, dtype=float)) for x in (p, v, a))
    each = np.all(p | v | a, axis=-1)
    pairs = (p[..., 0] == p[..., 1]) & (v[..., 0] == v[..., 1]) & (a[..., 0] == a[..., 1])
    return bool(np.all(each & pairs))


def _col3(name: str, x: ArrayLike | None, n: int) -> F32 | None:
    if x is None:
        return None
    arr = np.ascontiguousarray(np.asarray(x, dtype=np.float32))
    if arr.shape != (n, 3):
        raise SimConfigError(f"SetpointTrack.{name}: expected shape ({n}, 3), got {arr.shape}")
    if np.isinf(arr).any():
        raise SimConfigError(f"SetpointTrack.{name}: infinite values (use NaN for 'not controlled')")
    return arr


def _col1(name: str, x: ArrayLike | None, n: int) -> F32 | None:
    if x is None:
        return None
    arr = np.ascontiguousarray(np.asarray(x, dtype=np.float32))
    if arr.shape != (n,):
        raise SimConfigError(f"SetpointTrack.{name}: expected shape ({n},), got {arr.shape}")
    if np.isinf(arr).any():
        raise SimConfigError(f"SetpointTrack.{name}: infinite values")
    return arr


class SetpointTrack:
    """A setpoint stream at a fixed rate, zero-order held, the last row held after the end.

    Args:
        rate_hz: setpoint rate, Hz (the thesis streamed 50 Hz).
        pos_ned_m / vel_ned_m_s / acc_ned_m_s2: (N, 3) NED arrays or None (= all NaN).
        yaw_rad / yaw_rate_rad_s: (N,) or None.
        t0_s: simulation time of row 0, s.
    """

    def __init__(self, rate_hz: float, pos_ned_m: ArrayLike | None = None,
                 vel_ned_m_s: ArrayLike | None = None, acc_ned_m_s2: ArrayLike | None = None,
                 yaw_rad: ArrayLike | None = None, yaw_rate_rad_s: ArrayLike | None = None,
                 t0_s: float = 0.0) -> None:
        if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and 0.1 <= rate_hz <= 10000):
            raise SimConfigError(f"SetpointTrack.rate_hz: must be in [0.1, 10000] Hz, got {rate_hz!r}")
        if not (math.isfinite(t0_s) and t0_s >= 0.0):
            raise SimConfigError(f"SetpointTrack.t0_s: must be finite and >= 0, got {t0_s!r}")
        n = next((len(np.asarray(x)) for x in (pos_ned_m, vel_ned_m_s, acc_ned_m_s2) if x is not None), 0)
        if n < 1:
            raise SimConfigError("SetpointTrack: needs at least one row of pos, vel or acc")
        self.rate_hz = float(rate_hz)
        self.t0_s = float(t0_s)
        self.pos_ned_m = _col3("pos_ned_m", pos_ned_m, n)
        self.vel_ned_m_s = _col3("vel_ned_m_s", vel_ned_m_s, n)
        self.acc_ned_m_s2 = _col3("acc_ned_m_s2", acc_ned_m_s2, n)
        self.yaw_rad = _col1("yaw_rad", yaw_rad, n)
        self.yaw_rate_rad_s = _col1("yaw_rate_rad_s", yaw_rate_rad_s, n)
        nan = np.full((n, 3), np.nan)
        if not valid_axes(*(x if x is not None else nan for x in (self.pos_ned_m, self.vel_ned_m_s,
                                                                  self.acc_ned_m_s2))):
            raise SimConfigError(
                "SetpointTrack: a row fails PX4's input check (each axis needs pos, vel or acc; "
                "north/east together)"
            )
        self.n = n

    @property
    def duration_s(self) -> float:
        return self.n / self.rate_hz

    def t_s(self) -> NDArray[np.float64]:
        return self.t0_s + np.arange(self.n) / self.rate_hz

    @classmethod
    def from_trajectory(cls, traj: Any, type_mask: int = MASK_POSITION_VELOCITY_ACCELERATION,
                        acc_feedforward: str = "acc_ff", t0_s: float = 0.0) -> "SetpointTrack":
        """From a ``bambi_fw.trajectory.Trajectory``, with the fields the type_mask keeps.

        acc_feedforward: "acc_ff" sends ``traj.acc_ff_ned`` (kinematic acceleration plus the
        generator's drag compensation), "acc" sends the kinematic ``traj.acc_ned``.
        """
        if acc_feedforward not in ("acc_ff", "acc"):
            raise SimConfigError("acc_feedforward: must be 'acc_ff' or 'acc'")
        acc = getattr(traj, "acc_ff_ned", None) if acc_feedforward == "acc_ff" else traj.acc_ned
        if acc is None:
            acc = traj.acc_ned
        n = len(traj.t_s)
        mask_cols = []
        for arr, bits in ((traj.pos_ned, (IGNORE_PX, IGNORE_PY, IGNORE_PZ)),
                          (traj.vel_ned, (IGNORE_VX, IGNORE_VY, IGNORE_VZ)),
                          (acc, (IGNORE_AX, IGNORE_AY, IGNORE_AZ))):
            a = np.array(arr, dtype=np.float64, copy=True).reshape(n, 3)
            for i, b in enumerate(bits):
                if type_mask & b:
                    a[:, i] = np.nan
            mask_cols.append(a if not np.isnan(a).all() else None)
        yaw = None if type_mask & IGNORE_YAW else np.asarray(traj.yaw_rad)
        yr = None if type_mask & IGNORE_YAW_RATE else np.asarray(traj.yaw_rate_rad_s)
        return cls(float(traj.rate_hz), mask_cols[0], mask_cols[1], mask_cols[2], yaw, yr, t0_s)
