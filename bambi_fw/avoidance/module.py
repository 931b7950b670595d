"""The avoidance module: a thin typed layer over the C core (bf_avoidance_*)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance.messages import OBSTACLE_MSG_DTYPE, ObstacleDistance
from bambi_fw.avoidance.convert import real, real_array, uint, uint64_array
from bambi_fw.avoidance.params import AvoidanceParams
from bambi_fw.errors import ConfigError, InputError, check
from bambi_fw.status import Status

FloatArray = npt.NDArray[np.float32]

FLAG_ACTIVE = int(lib.BF_AVOIDANCE_FLAG_ACTIVE)
FLAG_STALE = int(lib.BF_AVOIDANCE_FLAG_STALE)
FLAG_SATURATED = int(lib.BF_AVOIDANCE_FLAG_SATURATED)
FLAG_PROFILE_THESIS2018 = int(lib.BF_AVOIDANCE_FLAG_PROFILE_THESIS2018)
FLAG_NO_DATA = int(lib.BF_AVOIDANCE_FLAG_NO_DATA)
FLAG_BRAKING = int(lib.BF_AVOIDANCE_FLAG_BRAKING)
FLAG_PROFILE_EQ2018 = int(lib.BF_AVOIDANCE_FLAG_PROFILE_EQ2018)
FLAG_BRAKE_INFEASIBLE = int(lib.BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE)
FLAG_BEARING_VALID = int(lib.BF_AVOIDANCE_FLAG_BEARING_VALID)
FLAG_HELD = int(lib.BF_AVOIDANCE_FLAG_HELD)
#: flags that go on the wire in COLLISION_AVOIDANCE_STATUS.flags
WIRE_FLAGS_MASK = (FLAG_ACTIVE | FLAG_STALE | FLAG_SATURATED | FLAG_PROFILE_THESIS2018 | FLAG_NO_DATA
                   | FLAG_BRAKING | FLAG_PROFILE_EQ2018 | FLAG_BRAKE_INFEASIBLE)


@dataclass(frozen=True)
class AvoidanceReport:
    """What the last cycle did (mirrors COLLISION_AVOIDANCE_STATUS). Thrust: normalised, NED."""

    time_us: int
    desired_thrust_ned: tuple[float, float, float]
    lowest_distance_m: float
    lowest_distance_filtered_m: float
    avoidance_thrust_ne: tuple[float, float]
    #: braking layer's correction of the last apply, NE, normalised (before saturation)
    brake_thrust_ne: tuple[float, float]
    #: stopping margin h of the element the braking layer acted on, m (0 when it did not)
    brake_margin_m: float
    thrust_sp_ne: tuple[float, float]
    #: NED bearing of the obstacle, clockwise from north, rad; NaN when unknown
    obstacle_bearing_rad: float
    last_status: Status
    valid_count: int
    flags: int

    @property
    def active(self) -> bool:
        return bool(self.flags & FLAG_ACTIVE)

    @property
    def stale(self) -> bool:
        return bool(self.flags & FLAG_STALE)

    @property
    def saturated(self) -> bool:
        return bool(self.flags & FLAG_SATURATED)

    @property
    def braking(self) -> bool:
        return bool(self.flags & FLAG_BRAKING)

    @property
    def brake_infeasible(self) -> bool:
        return bool(self.flags & FLAG_BRAKE_INFEASIBLE)

    @property
    def held(self) -> bool:
        """A held reading stood in for the last scan's (the braking layer's hold)."""
        return bool(self.flags & FLAG_HELD)

    def to_mavlink(self) -> Any:
        """COLLISION_AVOIDANCE_STATUS (bambi dialect) for this report."""
        from bambi_fw.mavlink.dialect import dialect

        return dialect().MAVLink_collision_avoidance_status_message(
            self.time_us,
            list(self.desired_thrust_ned),
            self.lowest_distance_m,
            self.lowest_distance_filtered_m,
            self.avoidance_thrust_ne[0],
            self.avoidance_thrust_ne[1],
            self.thrust_sp_ne[0],
            self.thrust_sp_ne[1],
            self.obstacle_bearing_rad,
            int(self.last_status),
            self.flags & WIRE_FLAGS_MASK,
            self.brake_thrust_ne[0],
            self.brake_thrust_ne[1],
            self.brake_margin_m,
        )


@dataclass(frozen=True)
class BatchResult:
    """Outputs of :meth:`Avoidance.batch`, one row per cycle."""

    thrust_ne: FloatArray          #: (n, 2) repulsive thrust, NE, normalised
    thrust_sp_ned: FloatArray      #: (n, 3) saturated setpoint, NED
    distance_m: FloatArray         #: (n, 2) nearest distance raw / filtered, m
    status: npt.NDArray[np.int32]  #: (n, 3) ingest / thrust / apply status codes


def _vec(name: str, value: Any, n: int, bound: float) -> FloatArray:
    return real_array(name, value, (n,), InputError, bound=bound, dtype=np.float32)


def _time_us(now_us: Any) -> int:
    return uint("now_us", now_us, 64, InputError)


class Avoidance:
    """Reactive avoidance: ingest scans, get the repulsive thrust, apply it to a setpoint.

    Frames: thrusts and velocities are NED, yaw is NED (clockwise from north), rad.
    Thrust unit: PX4 normalised thrust (hover about 0.5). Every method validates its
    input before calling C, so a rejected input leaves the module unchanged.
    """

    def __init__(self, params: AvoidanceParams | None = None) -> None:
        if params is not None and not isinstance(params, AvoidanceParams):
            raise ConfigError(f"params: expected AvoidanceParams, got {type(params).__name__}")
        self.params = params if params is not None else AvoidanceParams()
        self._state = ffi.new("bf_avoidance_t *")
        self._cfg = self.params.to_c()
        check(lib.bf_avoidance_init(self._state, self._cfg))
        self._out2 = ffi.new("float[2]")
        self._out3 = ffi.new("float[3]")

    def reset(self) -> None:
        """Back to "no data", same parameters."""
        check(lib.bf_avoidance_init(self._state, self._cfg))

    def ingest(self, msg: ObstacleDistance, yaw_rad: float, now_us: int) -> Status:
        """Ingest one OBSTACLE_DISTANCE received at ``now_us`` (us, monotonic).

        Returns Status.BF_OK or Status.BF_INFO_NO_VALID; raises InvalidMessageError /
        InputError naming the field for a rejected message.
        """
        if not isinstance(msg, ObstacleDistance):
            raise InputError(f"msg: expected ObstacleDistance, got {type(msg).__name__}")
        # a real number here; its finiteness and range are C's (BF_ERR_INGEST_YAW): an inf or
        # 1e7 is still handed over so that the C status is the one answer
        if not isinstance(yaw_rad, (int, float, np.integer, np.floating)) or isinstance(yaw_rad, (bool, np.bool_)):
            raise InputError(f"yaw_rad: expected a real number, got {type(yaw_rad).__name__} {yaw_rad!r:.40}")
        try:
            yaw = float(yaw_rad)
        except OverflowError:
            raise InputError("yaw_rad: must be finite and |yaw_rad| <= 1e6") from None
        t = _time_us(now_us)
        rec = msg.record
        ptr = ffi.cast("const bf_obstacle_msg_t *", ffi.from_buffer(rec))
        return check(lib.bf_avoidance_ingest(self._state, ptr, yaw, t))

    def thrust(self, now_us: int, vel_ned: Any = None) -> FloatArray:
        """Repulsive thrust for this cycle, NE (2,), normalised; ``vel_ned`` m/s (3,) or None."""
        t = _time_us(now_us)
        vel = ffi.NULL
        if vel_ned is not None:
            v = _vec("vel_ned", vel_ned, 3, 1000.0)
            vel = ffi.from_buffer("float[]", v)
        check(lib.bf_avoidance_thrust(self._state, t, vel, self._out2))
        return np.array([self._out2[0], self._out2[1]], dtype=np.float32)

    def apply(self, thrust_sp_ned: Any) -> FloatArray:
        """Add the last repulsive thrust to ``thrust_sp_ned`` (3,) and saturate; returns NED (3,)."""
        sp = _vec("thrust_sp_ned", thrust_sp_ned, 3, 1000.0)
        check(lib.bf_avoidance_apply(self._state, ffi.from_buffer("float[]", sp), self._out3))
        return np.array([self._out3[0], self._out3[1], self._out3[2]], dtype=np.float32)

    @property
    def report(self) -> AvoidanceReport:
        """Report of the last cycle."""
        r = ffi.new("bf_avoidance_report_t *")
        check(lib.bf_avoidance_get_report(self._state, r))
        bearing = float(r.obstacle_bearing_rad) if r.flags & FLAG_BEARING_VALID else math.nan
        return AvoidanceReport(
            time_us=int(r.time_us),
            desired_thrust_ned=(
                float(r.desired_thrust_ned[0]),
                float(r.desired_thrust_ned[1]),
                float(r.desired_thrust_ned[2]),
            ),
            lowest_distance_m=float(r.lowest_distance_m),
            lowest_distance_filtered_m=float(r.lowest_distance_filtered_m),
            avoidance_thrust_ne=(float(r.avoidance_thrust_ne[0]), float(r.avoidance_thrust_ne[1])),
            brake_thrust_ne=(float(r.brake_thrust_ne[0]), float(r.brake_thrust_ne[1])),
            brake_margin_m=float(r.brake_margin_m),
            thrust_sp_ne=(float(r.thrust_sp_ne[0]), float(r.thrust_sp_ne[1])),
            obstacle_bearing_rad=bearing,
            last_status=Status(r.last_status),
            valid_count=int(r.valid_count),
            flags=int(r.flags),
        )

    @property
    def c_state(self) -> Any:
        """The ``bf_avoidance_t *`` this object owns, for other C entry points of the
        module (e.g. the MAVLink frame path). It stays valid while this object lives."""
        return self._state

    def state_bytes(self) -> bytes:
        """Raw copy of the C state (for tests that a rejected input changes nothing)."""
        return bytes(ffi.buffer(self._state))

    def batch(
        self,
        msgs: np.ndarray,
        yaw_rad: Any,
        now_us: Any,
        thrust_sp_ned: Any | None = None,
        vel_ned: Any | None = None,
    ) -> BatchResult:
        """Run n cycles (ingest -> thrust -> apply) in one C call.

        Args:
            msgs: (n,) array of OBSTACLE_MSG_DTYPE (see ``as_record_array``); used without a copy
                when C-contiguous.
            yaw_rad: (n,) float32 vehicle yaw, NED, rad.
            now_us: (n,) uint64 receive times, us.
            thrust_sp_ned: (n, 3) float32 setpoints, or None to skip the apply step.
            vel_ned: (n, 3) float32 vehicle velocity, m/s, or None.
        """
        if not isinstance(msgs, np.ndarray) or msgs.dtype != OBSTACLE_MSG_DTYPE or msgs.ndim != 1:
            raise InputError("msgs: expected a 1-D array of OBSTACLE_MSG_DTYPE (as_record_array)")
        n = msgs.shape[0]
        msgs_c = np.ascontiguousarray(msgs)
        # every array converted and checked once, here: a time of -1, NaN, 1e30 or 1.7 is
        # refused (never wrapped to uint64 or truncated); per-cycle ranges stay C's
        yaw = real_array("yaw_rad", yaw_rad, (n,), InputError)
        t = uint64_array("now_us", now_us, (n,), InputError)
        sp = None if thrust_sp_ned is None else real_array("thrust_sp_ned", thrust_sp_ned, (n, 3), InputError)
        vel = None if vel_ned is None else real_array("vel_ned", vel_ned, (n, 3), InputError)
        out = BatchResult(
            thrust_ne=np.zeros((n, 2), np.float32),
            thrust_sp_ned=np.zeros((n, 3), np.float32),
            distance_m=np.zeros((n, 2), np.float32),
            status=np.zeros((n, 3), np.int32),
        )
        fb = ffi.from_buffer
        check(lib.bf_avoidance_batch(
            self._state, n, ffi.cast("const bf_obstacle_msg_t *", fb(msgs_c)),
            fb("float[]", yaw), fb("uint64_t[]", t),
            ffi.NULL if vel is None else fb("float[]", vel),
            ffi.NULL if sp is None else fb("float[]", sp),
            fb("float[]", out.thrust_ne),
            ffi.NULL if sp is None else fb("float[]", out.thrust_sp_ned),
            fb("float[]", out.distance_m), fb("int32_t[]", out.status),
        ))
        return out
