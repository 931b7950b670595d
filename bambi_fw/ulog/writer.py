"""A ULog writer (PX4 file format, version 1), readable by pyulog, ulog_info and Flight Review.

pyulog can only re-serialise a log it parsed, so the writer is ours. Layout: file header,
flag bits ('B'), formats ('F'), info ('I'), parameters ('P'), then subscriptions ('A'),
data ('D') and logged strings ('L'). PX4 convention: a D message omits the trailing
``_padding`` fields of its format (pyulog reports "data corruption" otherwise).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Mapping, Sequence

MAGIC = b"ULog\x01\x12\x35"
VERSION = 1

_TYPES: dict[str, str] = {
    "int8_t": "b", "uint8_t": "B", "bool": "?", "char": "c",
    "int16_t": "h", "uint16_t": "H", "int32_t": "i", "uint32_t": "I",
    "int64_t": "q", "uint64_t": "Q", "float": "f", "double": "d",
}

#: ULog logging levels (syslog numbering, stored as ASCII digits)
LOG_LEVELS = {"emerg": 0, "alert": 1, "crit": 2, "err": 3, "warning": 4, "notice": 5,
              "info": 6, "debug": 7}


@dataclass(frozen=True)
class Field:
    """One field of a topic: C type, name, array length (0 = scalar)."""

    type: str
    name: str
    array: int = 0

    def __post_init__(self) -> None:
        if self.type not in _TYPES:
            raise ValueError(f"ULog field {self.name!r}: unknown type {self.type!r}")
        if self.array < 0:
            raise ValueError(f"ULog field {self.name!r}: array length must be >= 0")

    @property
    def spec(self) -> str:
        return f"{self.type}[{self.array}] {self.name}" if self.array else f"{self.type} {self.name}"

    @property
    def struct_code(self) -> str:
        c = _TYPES[self.type]
        return f"{self.array}{c}" if self.array else c


@dataclass(frozen=True)
class Topic:
    """A uORB-like message format. The first field must be ``uint64_t timestamp`` (us)."""

    name: str
    fields: tuple[Field, ...]

    def __post_init__(self) -> None:
        if not self.fields or self.fields[0] != Field("uint64_t", "timestamp"):
            raise ValueError(f"topic {self.name}: the first field must be uint64_t timestamp")

    @property
    def format_string(self) -> str:
        return f"{self.name}:" + "".join(f"{f.spec};" for f in self.fields)

    @property
    def data_fields(self) -> tuple[Field, ...]:
        """Fields written in D messages: trailing _padding fields dropped (PX4 convention)."""
        fs = list(self.fields)
        while fs and fs[-1].name.startswith("_padding"):
            fs.pop()
        return tuple(fs)

    def packer(self) -> struct.Struct:
        return struct.Struct("<" + "".join(f.struct_code for f in self.data_fields))


def _msg(msg_type: bytes, payload: bytes) -> bytes:
    if len(payload) > 0xFFFF:
        raise ValueError(f"ULog message {msg_type!r}: payload of {len(payload)} bytes is too long")
    return struct.pack("<HB", len(payload), msg_type[0]) + payload


def _kv(type_name: str, key: str, value: bytes) -> bytes:
    k = f"{type_name} {key}".encode()
    return struct.pack("<B", len(k)) + k + value


class ULogWriter:
    """Write one ULog file.

    Args:
        path: output file.
        topics: the formats to declare (each gets one subscription, multi id 0).
        info: info key/values (str, int or float), e.g. sys_name, ver_hw.
        params: parameters (int -> int32_t, float -> float).
        start_timestamp_us: file-header timestamp, us.
    """

    def __init__(self, path: str | Path, topics: Sequence[Topic], info: Mapping[str, Any] | None = None,
                 params: Mapping[str, int | float] | None = None, start_timestamp_us: int = 0) -> None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        self.path = Path(path)
        self._f: BinaryIO | None = open(path, "wb")
        self._ids: dict[str, tuple[int, struct.Struct, Topic]] = {}
        f = self._f
        f.write(MAGIC + bytes([VERSION]) + struct.pack("<Q", start_timestamp_us))
        f.write(_msg(b"B", bytes(8) + bytes(8) + bytes(24)))
        for t in topics:
            f.write(_msg(b"F", t.format_string.encode()))
        for k, v in (info or {}).items():
            f.write(_msg(b"I", _info(k, v)))
        for k, v in (params or {}).items():
            if isinstance(v, bool) or isinstance(v, int):
                f.write(_msg(b"P", _kv("int32_t", k, struct.pack("<i", int(v)))))
            else:
                f.write(_msg(b"P", _kv("float", k, struct.pack("<f", float(v)))))
        for i, t in enumerate(topics):
            f.write(_msg(b"A", struct.pack("<BH", 0, i) + t.name.encode()))
            self._ids[t.name] = (i, t.packer(), t)

    def write(self, topic: str, values: Sequence[Any]) -> None:
        """One D message; ``values`` in the order of the topic's data fields (arrays as sequences)."""
        if self._f is None:
            raise ValueError("ULogWriter: the file is closed")
        try:
            msg_id, packer, t = self._ids[topic]
        except KeyError:
            raise ValueError(f"ULogWriter: topic {topic!r} was not declared") from None
        flat: list[Any] = []
        for fld, v in zip(t.data_fields, values):
            if fld.array:
                seq = list(v)
                if len(seq) != fld.array:
                    raise ValueError(f"{topic}.{fld.name}: expected {fld.array} values, got {len(seq)}")
                flat.extend(seq)
            else:
                flat.append(v)
        if len(values) != len(t.data_fields):
            raise ValueError(f"{topic}: expected {len(t.data_fields)} values, got {len(values)}")
        self._f.write(_msg(b"D", struct.pack("<H", msg_id) + packer.pack(*flat)))

    def log(self, level: str, timestamp_us: int, text: str) -> None:
        """One logged string ('L'), e.g. a STATUSTEXT."""
        if self._f is None:
            raise ValueError("ULogWriter: the file is closed")
        lvl = LOG_LEVELS.get(level, 6)
        self._f.write(_msg(b"L", struct.pack("<BQ", ord(str(lvl)), int(timestamp_us)) + text.encode()[:4000]))

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    def __enter__(self) -> "ULogWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _info(key: str, value: Any) -> bytes:
    if isinstance(value, str):
        b = value.encode()
        return _kv(f"char[{len(b)}]", key, b)
    if isinstance(value, bool) or isinstance(value, int):
        return _kv("int32_t", key, struct.pack("<i", int(value)))
    return _kv("float", key, struct.pack("<f", float(value)))
