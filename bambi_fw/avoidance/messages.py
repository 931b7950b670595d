"""OBSTACLE_DISTANCE (#330) as a typed dataclass and as a numpy record array.

The numpy dtype mirrors the C struct ``bf_obstacle_msg_t`` field by field, with
offsets read from the compiled module, so a record array can be handed to the
C batch entry point without a copy.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance.convert import no_bool_or_str, real, uint
from bambi_fw.errors import InvalidMessageError

N_ELEMENTS: int = int(lib.BF_OBSTACLE_MAX_ELEMENTS)
UNUSED: int = int(lib.BF_OBSTACLE_UNUSED)
MAV_FRAME_GLOBAL: int = int(lib.BF_MAV_FRAME_GLOBAL)
MAV_FRAME_LOCAL_NED: int = int(lib.BF_MAV_FRAME_LOCAL_NED)
MAV_FRAME_BODY_FRD: int = int(lib.BF_MAV_FRAME_BODY_FRD)
MSGID_OBSTACLE_DISTANCE = 330


def _msg_dtype() -> np.dtype[Any]:
    fields = [
        ("time_usec", np.uint64, ()),
        ("distances_cm", np.uint16, (N_ELEMENTS,)),
        ("min_distance_cm", np.uint16, ()),
        ("max_distance_cm", np.uint16, ()),
        ("increment_f_deg", np.float32, ()),
        ("angle_offset_deg", np.float32, ()),
        ("sensor_type", np.uint8, ()),
        ("increment_deg", np.uint8, ()),
        ("frame", np.uint8, ()),
        ("reserved", np.uint8, ()),
    ]
    return np.dtype(
        {
            "names": [f[0] for f in fields],
            "formats": [(f[1], f[2]) if f[2] else f[1] for f in fields],
            "offsets": [ffi.offsetof("bf_obstacle_msg_t", f[0]) for f in fields],
            "itemsize": ffi.sizeof("bf_obstacle_msg_t"),
        }
    )


#: numpy dtype of one bf_obstacle_msg_t (C layout, no copies at the boundary)
OBSTACLE_MSG_DTYPE: np.dtype[Any] = _msg_dtype()


def _check_uint(name: str, value: Any, bits: int) -> int:
    return uint(name, value, bits, InvalidMessageError)


def _check_float(name: str, value: Any) -> float:
    # the C core checks the range (BF_ERR_OBSTACLE_*); here only what float32 can hold
    return real(name, value, InvalidMessageError, float32=True)


@dataclass(frozen=True, eq=False)
class ObstacleDistance:
    """One MAVLink OBSTACLE_DISTANCE message (every field, extensions included).

    Attributes:
        distances_cm: 72 distances, cm. UINT16_MAX = unused, max_distance_cm + 1 = no
            obstacle, 0 = touching.
        increment_deg: element width, deg, clockwise (uint8; ignored when increment_f_deg != 0).
        min_distance_cm: smallest distance the sensor measures, cm.
        max_distance_cm: largest distance the sensor measures, cm.
        increment_f_deg: element width, deg; positive clockwise, negative counter-clockwise.
        angle_offset_deg: bearing of element 0, deg, clockwise from north (GLOBAL/LOCAL_NED)
            or from body forward (BODY_FRD).
        frame: MAV_FRAME_GLOBAL (0), MAV_FRAME_LOCAL_NED (1) or MAV_FRAME_BODY_FRD (12).
        time_usec: sender timestamp, us.
        sensor_type: MAV_DISTANCE_SENSOR.
    """

    distances_cm: npt.NDArray[Any]  #: stored as a read-only uint16 copy
    increment_deg: int = 0
    min_distance_cm: int = 0
    max_distance_cm: int = 0
    increment_f_deg: float = 0.0
    angle_offset_deg: float = 0.0
    frame: int = MAV_FRAME_GLOBAL
    time_usec: int = 0
    sensor_type: int = 0
    _record: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # [150, True, ...] would become [150, 1, ...] in numpy: refused before
        no_bool_or_str("distances_cm", self.distances_cm, InvalidMessageError)
        try:
            d = np.asarray(self.distances_cm)
        except (TypeError, ValueError, OverflowError) as e:
            raise InvalidMessageError(f"distances_cm: not an integer array ({e})") from None
        if d.shape != (N_ELEMENTS,):
            raise InvalidMessageError(
                f"distances_cm: expected {N_ELEMENTS} elements, got shape {d.shape}; "
                f"pad unused elements with {UNUSED}"
            )
        if d.dtype.kind not in "iu" or d.min() < 0 or d.max() > UNUSED:
            raise InvalidMessageError("distances_cm: values must be integers in [0, 65535] (cm)")
        rec = np.zeros((), dtype=OBSTACLE_MSG_DTYPE)
        rec["distances_cm"] = d.astype(np.uint16)
        rec["increment_deg"] = _check_uint("increment_deg", self.increment_deg, 8)
        rec["min_distance_cm"] = _check_uint("min_distance_cm", self.min_distance_cm, 16)
        rec["max_distance_cm"] = _check_uint("max_distance_cm", self.max_distance_cm, 16)
        rec["increment_f_deg"] = _check_float("increment_f_deg", self.increment_f_deg)
        rec["angle_offset_deg"] = _check_float("angle_offset_deg", self.angle_offset_deg)
        rec["frame"] = _check_uint("frame", self.frame, 8)
        rec["time_usec"] = _check_uint("time_usec", self.time_usec, 64)
        rec["sensor_type"] = _check_uint("sensor_type", self.sensor_type, 8)
        frozen = d.astype(np.uint16, copy=True)
        frozen.setflags(write=False)
        object.__setattr__(self, "distances_cm", frozen)
        object.__setattr__(self, "_record", rec)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ObstacleDistance):
            return NotImplemented
        return self._record.tobytes() == other._record.tobytes()

    __hash__ = None  # type: ignore[assignment]

    @property
    def record(self) -> np.ndarray:
        """The message as a 0-d record of OBSTACLE_MSG_DTYPE (C layout)."""
        return self._record

    @classmethod
    def from_record(cls, rec: np.void | np.ndarray) -> "ObstacleDistance":
        """Build from one element of an OBSTACLE_MSG_DTYPE array."""
        return cls(
            distances_cm=np.array(rec["distances_cm"], dtype=np.uint16),
            increment_deg=int(rec["increment_deg"]),
            min_distance_cm=int(rec["min_distance_cm"]),
            max_distance_cm=int(rec["max_distance_cm"]),
            increment_f_deg=float(rec["increment_f_deg"]),
            angle_offset_deg=float(rec["angle_offset_deg"]),
            frame=int(rec["frame"]),
            time_usec=int(rec["time_usec"]),
            sensor_type=int(rec["sensor_type"]),
        )

    @classmethod
    def from_mavlink(cls, msg: Any) -> "ObstacleDistance":
        """Build from a pymavlink MAVLink_obstacle_distance_message."""
        if msg.get_msgId() != MSGID_OBSTACLE_DISTANCE:
            raise InvalidMessageError(
                f"msg: expected OBSTACLE_DISTANCE (#330), got {msg.get_type()}"
            )
        # the fields as they are: a hand-built message may hold 1.7 or "5", which the
        # checks of __post_init__ refuse by name (int() / a dtype here would round or parse)
        return cls(
            distances_cm=list(msg.distances),
            increment_deg=msg.increment,
            min_distance_cm=msg.min_distance,
            max_distance_cm=msg.max_distance,
            increment_f_deg=msg.increment_f,
            angle_offset_deg=msg.angle_offset,
            frame=msg.frame,
            time_usec=msg.time_usec,
            sensor_type=msg.sensor_type,
        )

    def to_mavlink(self) -> Any:
        """The pymavlink message object (bambi dialect), ready for ``mav.send``."""
        from bambi_fw.mavlink.dialect import dialect

        return dialect().MAVLink_obstacle_distance_message(
            self.time_usec,
            self.sensor_type,
            [int(x) for x in self.distances_cm],
            self.increment_deg,
            self.min_distance_cm,
            self.max_distance_cm,
            float(np.float32(self.increment_f_deg)),
            float(np.float32(self.angle_offset_deg)),
            self.frame,
        )


def as_record_array(msgs: "list[ObstacleDistance]") -> np.ndarray:
    """Stack messages into a contiguous OBSTACLE_MSG_DTYPE array for the batch call."""
    out = np.zeros(len(msgs), dtype=OBSTACLE_MSG_DTYPE)
    for i, m in enumerate(msgs):
        out[i] = m.record
    return out
