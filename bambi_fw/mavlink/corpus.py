"""MAVLink test streams made with pymavlink: fuzz seeds, the fuzz dictionary, and the
building blocks the differential tests mutate.

Everything here is deterministic for a given seed. Frames come from pymavlink's
encoder (``MAVLink_*_message.pack``), or, where pymavlink cannot produce them (a
payload cut at an arbitrary length, a wrong CRC, unknown ids, bad incompat flags),
from :func:`build_frame`, which frames raw payload bytes with pymavlink's X.25 and
the dialect's CRC_EXTRA.

Fuzz inputs carry CONFIG_BYTES of configuration in front of the stream; the layout
is documented in native/fuzz/bf_fuzz_frame.c (mode bits, chunk seed, setpoint and
velocity choices).
"""

from __future__ import annotations

import hashlib
import random
import struct
from pathlib import Path
from typing import Any, Iterator, Sequence

from bambi_fw.mavlink.dialect import dialect, new_mavlink

MAGIC_V2 = 0xFD
MAGIC_V1 = 0xFE
IFLAG_SIGNED = 0x01
SIGNATURE_LEN = 13
MSGID_OBSTACLE_DISTANCE = 330
MSGID_CA_STATUS = 52330
#: bytes of fuzz-target configuration in front of every fuzz input
CONFIG_BYTES = 4
#: mode bit of the fuzz target: re-checksum frame-shaped runs before feeding
MODE_CRC_REPAIR = 0x08

#: anchors-collision.md §5: c_library_v2 testsuite values, seq 0, CRC 0xFAEA (179 bytes)
ANCHOR_TESTSUITE = bytes.fromhex(
    "fda700000001014a0100ffffae705fb94b01"
    + "".join(v.to_bytes(2, "little").hex() for v in range(17651, 17723))
    + "33629b62d91c00608c4400e08f4477"
    + "eafa"
)
#: anchors-collision.md §5: realistic BODY_FRD scan, seq 1, CRC 0xE122 (179 bytes)
ANCHOR_REALISTIC = bytes.fromhex(
    "fda700000101014a010040420f0000000000"
    + "f401" * 5
    + "e903" * 67
    + "1400e803000500000000000000000c"
    + "22e1"
)
ANCHOR_CRCS = {ANCHOR_TESTSUITE: 0xFAEA, ANCHOR_REALISTIC: 0xE122}

_INT_RANGES = {
    "uint8_t": (0, 0xFF), "int8_t": (-0x80, 0x7F),
    "uint16_t": (0, 0xFFFF), "int16_t": (-0x8000, 0x7FFF),
    "uint32_t": (0, 0xFFFFFFFF), "int32_t": (-0x80000000, 0x7FFFFFFF),
    "uint64_t": (0, 0xFFFFFFFFFFFFFFFF), "int64_t": (-0x8000000000000000, 0x7FFFFFFFFFFFFFFF),
}
_SPECIAL_F32 = (0.0, -0.0, float("nan"), float("inf"), float("-inf"), 1e-45, 3.4028234663852886e38)


def message_classes() -> dict[int, Any]:
    """msgid -> pymavlink message class, for every message of the bambi dialect."""
    return dict(sorted(dialect().mavlink_map.items()))


def crc_extra(msgid: int) -> int:
    """CRC_EXTRA of a dialect message (KeyError for ids outside the dialect)."""
    return int(message_classes()[msgid].crc_extra)


def x25(data: bytes) -> int:
    """pymavlink's X.25 CRC of data."""
    return int(dialect().x25crc(bytearray(data)).crc)


def build_frame(
    msgid: int,
    payload: bytes,
    *,
    seq: int = 0,
    sysid: int = 1,
    compid: int = 1,
    version: int = 2,
    incompat: int = 0,
    compat: int = 0,
    signature: bytes | None = None,
    extra: int | None = None,
    crc: int | None = None,
) -> bytes:
    """Frame raw payload bytes (any length 0..255, nothing trimmed) as MAVLink 1 or 2.

    Args:
        extra: CRC_EXTRA to checksum with; default the dialect's (0 for unknown ids).
        crc: write this CRC instead of the correct one.
        signature: 13 bytes appended, and the SIGNED flag set (MAVLink 2 only).
    """
    if len(payload) > 255:
        raise ValueError("payload: at most 255 bytes")
    if version == 1:
        header = bytes([MAGIC_V1, len(payload), seq & 0xFF, sysid & 0xFF, compid & 0xFF,
                        msgid & 0xFF])
    else:
        if signature is not None:
            incompat |= IFLAG_SIGNED
        header = bytes([MAGIC_V2, len(payload), incompat & 0xFF, compat & 0xFF, seq & 0xFF,
                        sysid & 0xFF, compid & 0xFF]) + (msgid & 0xFFFFFF).to_bytes(3, "little")
    if extra is None:
        extra = int(message_classes()[msgid].crc_extra) if msgid in message_classes() else 0
    if crc is None:
        crc = x25(header[1:] + payload + bytes([extra & 0xFF]))
    frame = header + payload + struct.pack("<H", crc & 0xFFFF)
    if signature is not None and version == 2:
        if len(signature) != SIGNATURE_LEN:
            raise ValueError("signature: 13 bytes (link id, 6-byte timestamp, 6-byte signature)")
        frame += signature
    return frame


def _f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


def random_fields(cls: Any, rng: random.Random, *, specials: bool = False) -> list[Any]:
    """Constructor arguments (XML field order) with random values of the right types."""
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths))

    def one(t: str) -> Any:
        if t in _INT_RANGES:
            lo, hi = _INT_RANGES[t]
            if specials and rng.random() < 0.3:
                return rng.choice((lo, hi, 0))
            return rng.randint(lo, hi)
        if specials and rng.random() < 0.3:
            return rng.choice(_SPECIAL_F32)
        return _f32(rng.uniform(-1e4, 1e4)) if t == "float" else rng.uniform(-1e9, 1e9)

    args: list[Any] = []
    for name, t in zip(cls.fieldnames, cls.fieldtypes):
        n = lengths[name]
        if t == "char":
            args.append(bytes(rng.randrange(32, 127) for _ in range(rng.randrange(0, n + 1))))
        else:
            args.append([one(t) for _ in range(n)] if n else one(t))
    return args


def pack(msg: Any, *, seq: int = 0, sysid: int = 1, compid: int = 1, version: int = 2,
         signing_key: bytes | None = None, link_id: int = 0, timestamp: int = 1) -> bytes:
    """Encode a pymavlink message (MAVLink 2 trims trailing zero payload bytes)."""
    mav: Any = new_mavlink(sysid, compid)
    mav.seq = seq & 0xFF
    if signing_key is not None:
        mav.signing.secret_key = signing_key
        mav.signing.sign_outgoing = True
        mav.signing.link_id = link_id
        mav.signing.timestamp = timestamp
    return bytes(msg.pack(mav, force_mavlink1=version == 1))


def obstacle_message(rng: random.Random, *, kind: str = "random") -> Any:
    """A pymavlink OBSTACLE_DISTANCE: "scan" (a plausible lidar scan the module accepts),
    "trimmed" (extensions zero, tail zero: MAVLink 2 cuts the payload), "hostile"
    (NaN/inf/huge angles, bad frames, min > max, all unused) or "random"."""
    d = dialect()
    if kind == "random":
        kind = rng.choice(("scan", "scan", "trimmed", "hostile"))
    dmax = rng.randint(100, 4000)
    dmin = rng.randint(0, dmax // 4)
    k = rng.randint(1, 72)
    dist = [rng.choice((rng.randint(dmin, dmax), dmax + 1, 0, 65535)) for _ in range(k)]
    dist += [65535] * (72 - k)
    inc, inc_f, off, frame = rng.randint(1, 10), 0.0, 0.0, rng.choice((0, 1, 12))
    if rng.random() < 0.5:
        inc_f = _f32(rng.choice((-1.0, 1.0)) * rng.uniform(0.25, 10.0))
        off = _f32(rng.uniform(-360.0, 360.0))
    if kind == "trimmed":
        inc_f, off, frame = 0.0, 0.0, 0
        cut = rng.randint(0, 72)
        dist = dist[:cut] + [0] * (72 - cut)
    elif kind == "hostile":
        inc_f = rng.choice((float("nan"), float("inf"), -400.0, 360.0, 1e-45, inc_f))
        off = rng.choice((float("-inf"), float("nan"), 1.0e6, 1.0000001e6, -1e30, off))
        frame = rng.choice((frame, 7, 8, 255))
        inc = rng.choice((0, 255, inc))
        if rng.random() < 0.3:
            dmin, dmax = dmax, dmin
        if rng.random() < 0.2:
            dist = [rng.choice((0, 1, 65534, 65535)) for _ in range(72)]
    return d.MAVLink_obstacle_distance_message(
        rng.randrange(1 << 64), rng.randrange(5), dist, inc, dmin, dmax, inc_f, off, frame)


def ca_status_message(rng: random.Random) -> Any:
    """A pymavlink COLLISION_AVOIDANCE_STATUS, sometimes with NaN/inf floats."""
    cls = message_classes()[MSGID_CA_STATUS]
    return cls(*random_fields(cls, rng, specials=rng.random() < 0.5))


def message_frames(rng: random.Random) -> Iterator[tuple[str, bytes]]:
    """One pymavlink-encoded frame of every dialect message (plus MAVLink 1 for ids < 256)."""
    for msgid, cls in message_classes().items():
        msg = cls(*random_fields(cls, rng, specials=rng.random() < 0.2))
        yield f"msg-{msgid}", pack(msg, seq=rng.randrange(256), sysid=rng.randrange(256),
                                   compid=rng.randrange(256))
        if msgid < 256:
            yield f"msg-{msgid}-v1", pack(msg, seq=rng.randrange(256), version=1)


def obstacle_frames(rng: random.Random, n: int = 40) -> Iterator[tuple[str, bytes]]:
    """#330 frames: scans, trimmed payloads, hostile values, cut payloads, signed frames."""
    for i in range(n):
        kind = ("scan", "trimmed", "hostile")[i % 3]
        yield f"330-{kind}-{i}", pack(obstacle_message(rng, kind=kind), seq=i)
    full = pack(obstacle_message(rng, kind="scan"))
    for cut in (0, 1, 8, 100, 151, 152, 157, 158, 159, 166):
        # a payload cut at any length: the receiver zero-extends it
        yield f"330-cut-{cut}", build_frame(MSGID_OBSTACLE_DISTANCE, full[10:10 + cut], seq=cut)
    key = bytes(range(32))
    for i in range(4):
        yield f"330-signed-{i}", pack(obstacle_message(rng, kind="scan"), seq=i,
                                      signing_key=key, link_id=i, timestamp=1000 + i)


def error_frames(rng: random.Random) -> Iterator[tuple[str, bytes]]:
    """Frames every receiver must drop: bad CRC, unknown ids, bad incompat flags."""
    good = pack(obstacle_message(rng, kind="scan"))
    yield "crc-flip", good[:-2] + bytes([good[-2] ^ 0x01, good[-1]])
    yield "payload-flip", good[:50] + bytes([good[50] ^ 0x80]) + good[51:]
    yield "unknown-id", build_frame(0x123456, bytes(rng.randrange(256) for _ in range(20)))
    yield "unknown-id-signed", build_frame(60000, b"\x01\x02", signature=bytes(13))
    yield "incompat-0x02", good[:2] + b"\x02" + good[3:]
    yield "incompat-0xff", good[:2] + b"\xff" + good[3:]
    yield "signed-bad-crc", build_frame(MSGID_OBSTACLE_DISTANCE, good[10:-2], crc=0,
                                        signature=bytes(range(13)))
    yield "len-too-long", good[:1] + b"\xff" + good[2:]
    yield "len-zero", build_frame(MSGID_OBSTACLE_DISTANCE, b"")
    yield "magic-in-payload", build_frame(MSGID_OBSTACLE_DISTANCE, b"\xfd\xfe" * 40)


def seed_streams(seed: int = 0) -> Iterator[tuple[str, bytes]]:
    """Named byte streams (without the fuzz-config prefix) for the seed corpus."""
    rng = random.Random(seed)
    yield "anchor-testsuite", ANCHOR_TESTSUITE
    yield "anchor-realistic", ANCHOR_REALISTIC
    yield "anchors-glued", ANCHOR_TESTSUITE + ANCHOR_REALISTIC + ANCHOR_REALISTIC
    singles = list(message_frames(rng)) + list(obstacle_frames(rng)) + list(error_frames(rng))
    singles += [(f"ca-status-{i}", pack(ca_status_message(rng), seq=i)) for i in range(8)]
    yield from singles
    frames = [f for _, f in singles]
    scans = [pack(obstacle_message(rng, kind="scan"), seq=i) for i in range(16)]
    for i in range(40):
        # glued streams with garbage between frames, cut at random points
        parts: list[bytes] = []
        for _ in range(rng.randint(2, 8)):
            parts.append(rng.choice(scans) if rng.random() < 0.5 else rng.choice(frames))
            if rng.random() < 0.4:
                parts.append(bytes(rng.randrange(256) for _ in range(rng.randint(1, 20))))
        stream = b"".join(parts)
        if i % 2:
            a = rng.randrange(len(stream) // 4 + 1)
            b = rng.randrange(a + 1, len(stream) + 1)
            stream = stream[a:b]
        yield f"glued-{i}", stream
    yield "scan-sequence", b"".join(scans)


def fuzz_input(stream: bytes, config: Sequence[int]) -> bytes:
    """Prefix a stream with the fuzz target's CONFIG_BYTES of configuration."""
    if len(config) != CONFIG_BYTES:
        raise ValueError(f"config: {CONFIG_BYTES} bytes")
    return bytes(config) + stream


def write_seed_corpus(directory: Path, seed: int = 0) -> int:
    """Write the seed corpus (files named by content hash, as libFuzzer does); returns the count."""
    directory.mkdir(parents=True, exist_ok=True)
    rng = random.Random(seed + 1)
    n = 0
    for name, stream in seed_streams(seed):
        mode = rng.randrange(256)
        if name.startswith(("330", "anchor", "scan", "glued")):
            mode &= ~0xC0  # a finite yaw, so the scans reach thrust and apply
        cfg = (mode, rng.randrange(256), rng.choice((0, 0, 1, 3, 5, 6, 7, 8)), rng.randrange(8))
        data = fuzz_input(stream, cfg)
        (directory / hashlib.sha1(data).hexdigest()).write_bytes(data)
        n += 1
    return n


def dictionary_entries() -> list[tuple[str, bytes]]:
    """Dialect-derived libFuzzer dictionary entries: every message id (3 bytes, as on
    the MAVLink 2 wire) and every payload length. The structural tokens (magics, header
    prefixes, float sentinels) are in native/fuzz/mavlink.dict."""
    entries: list[tuple[str, bytes]] = []
    lengths: set[int] = set()
    for msgid, cls in message_classes().items():
        entries.append((f"id_{msgid}", msgid.to_bytes(3, "little")))
        lengths.add(cls.unpacker.size)
    for size in sorted(lengths):
        entries.append((f"len_{size}", bytes([size & 0xFF])))
    return entries


def write_dictionary(path: Path, base: str = "") -> int:
    """Write a libFuzzer dictionary: ``base`` (dictionary text, e.g. native/fuzz/mavlink.dict)
    followed by dictionary_entries(). Returns the number of entries."""
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [line for line in base.splitlines() if line.strip()]
    lines.append("# generated from the dialect by bambi_fw.mavlink.corpus")
    for name, value in dictionary_entries():
        lines.append(f'{name}="' + "".join(f"\\x{b:02x}" for b in value) + '"')
    path.write_text("\n".join(lines) + "\n")
    return sum(1 for line in lines if not line.lstrip().startswith("#"))
