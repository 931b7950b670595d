"""One exception tree for the whole package; one exception per C status code.

Every error raised for bad input names the offending field and how to fix it.
"""

from __future__ import annotations

from bambi_fw._native import lib
from bambi_fw.status import Status


class BambiError(Exception):
    """Root of every exception bambi_fw raises on purpose."""


class BambiValueError(BambiError, ValueError):
    """An input value is invalid; the message names the field and the fix."""


class InvalidMessageError(BambiValueError):
    """An OBSTACLE_DISTANCE field is out of its documented range."""


class ConfigError(BambiValueError):
    """An avoidance parameter is out of range."""


class InputError(BambiValueError):
    """A per-cycle input (yaw, time, velocity, thrust setpoint) is invalid."""


class NativeStateError(BambiError, RuntimeError):
    """The C core reported an unexpected status (a bug, not bad input)."""


#: status -> (exception class, message naming the field and the fix)
STATUS_ERRORS: dict[int, tuple[type[BambiError], str]] = {
    int(lib.BF_ERR_NULL): (NativeStateError, "a required pointer was NULL"),
    int(lib.BF_ERR_OBSTACLE_INCREMENT): (
        InvalidMessageError,
        "increment/increment_f: both are 0 or |increment_f| > 360 deg; set the element width",
    ),
    int(lib.BF_ERR_OBSTACLE_RANGE): (
        InvalidMessageError,
        "min_distance/max_distance: max_distance must be > 0 and >= min_distance (cm)",
    ),
    int(lib.BF_ERR_OBSTACLE_FRAME): (
        InvalidMessageError,
        "frame: only MAV_FRAME_GLOBAL (0), MAV_FRAME_LOCAL_NED (1) and MAV_FRAME_BODY_FRD (12) "
        "are supported",
    ),
    int(lib.BF_ERR_OBSTACLE_ANGLE): (
        InvalidMessageError,
        "increment_f/angle_offset: must be finite and |angle_offset| <= 1e6 deg",
    ),
    int(lib.BF_ERR_INGEST_YAW): (InputError, "yaw_rad: must be finite and |yaw_rad| <= 1e6"),
    int(lib.BF_ERR_INGEST_TIME): (
        InputError,
        "now_us: earlier than the previous ingest; receive times must be monotonic",
    ),
    int(lib.BF_ERR_CONFIG_PROFILE): (ConfigError,
                                     "profile: must be 'spec', 'eq2018' or 'thesis2018'"),
    int(lib.BF_ERR_CONFIG_GAIN): (ConfigError, "gain/repulsion_range_m: gain must be finite and in "
                                  "[0, 100], repulsion_range_m in [0, 655] m (0 = max_distance)"),
    int(lib.BF_ERR_CONFIG_FILTER): (
        ConfigError,
        "filter_sample_rate_hz/filter_cutoff_hz: need sample rate > 0 and "
        "0 <= cutoff < sample_rate / 2 (0 disables the filter)",
    ),
    int(lib.BF_ERR_CONFIG_TIMEOUT): (ConfigError, "timeout_s: must be > 0"),
    int(lib.BF_ERR_CONFIG_TILT): (ConfigError, "tilt_max_rad: must be in (0, pi/2)"),
    int(lib.BF_ERR_CONFIG_THR_MAX): (ConfigError, "thr_max: must be in (0, 1]"),
    int(lib.BF_ERR_CONFIG_APPROACH): (
        ConfigError,
        "approach_gain/hover_thrust: approach_gain in [0, 100], hover_thrust in (0, 1]",
    ),
    int(lib.BF_ERR_CONFIG_BRAKE): (
        ConfigError,
        "d_keep_m/delay_s/gamma_per_s/gamma_clear_per_s/brake_accel_frac/brake_unseen/dist_tau_s/"
        "hold_s/hold_travel_m: need "
        "d_keep_m in [0, 20], delay_s in [0, 5], gamma_per_s and gamma_clear_per_s in (0, 100], "
        "brake_accel_frac in (0, 1], brake_unseen 0/1, dist_tau_s in [0, 10], hold_s in [0, 5], "
        "hold_travel_m in [0, 20], and (spec) "
        "hover_thrust < thr_max so that there is thrust left to brake with",
    ),
    int(lib.BF_ERR_APPLY_NOT_FINITE): (
        InputError,
        "thrust_sp_ned: every component must be finite with |value| <= 1000",
    ),
    int(lib.BF_ERR_THRUST_VELOCITY): (
        InputError,
        "vel_ned: every component must be finite with |value| <= 1000 m/s",
    ),
    int(lib.BF_ERR_THRUST_TIME): (
        InputError,
        "now_us: earlier than the last accepted scan or the previous thrust call; "
        "times must never go backwards",
    ),
}


# thrust() with a time earlier than the last accepted scan or the previous thrust() call
if hasattr(lib, "BF_ERR_THRUST_TIME"):
    STATUS_ERRORS[int(lib.BF_ERR_THRUST_TIME)] = (
        InputError,
        "now_us: earlier than the last accepted scan or the previous thrust call; "
        "time must never go backwards",
    )


def check(status: int) -> Status:
    """Return the status as an enum, raising the mapped exception for errors."""
    if status < 0:
        cls, msg = STATUS_ERRORS.get(status, (NativeStateError, "unknown status"))
        raise cls(f"{msg} [{Status(status).name if status in Status._value2member_map_ else status}]")
    return Status(status)
