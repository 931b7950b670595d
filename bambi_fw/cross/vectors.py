"""Cross-check vectors: numpy mirrors of native/arm/bf_xv.h, generation and file I/O.

A vector is one control cycle (ingest -> thrust -> apply) inside a sequence
(one module lifetime), so filter state, the direction table cache and the
stale-data timeout carry over from cycle to cycle. Generation is vectorised and
deterministic per seed.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from bambi_fw._native import ffi, lib
from bambi_fw.avoidance.messages import OBSTACLE_MSG_DTYPE
from bambi_fw.cross.errors import CrossCheckError

MAGIC = 0x56584642  # "BFXV", BF_XV_MAGIC
OUT_MAGIC = 0x4F584642  # "BFXO", BF_XV_OUT_MAGIC
VERSION = 1
OPT_NO_INGEST = 1
OPT_NO_VEL = 2
NOT_CALLED = 0x7FFFFFFF  # BF_XV_NOT_CALLED
FILL_BITS = 0x7FC0BEEF  # BF_XV_FILL_BITS

N_EL = int(lib.BF_OBSTACLE_MAX_ELEMENTS)
UNUSED = int(lib.BF_OBSTACLE_UNUSED)
PROFILE_SPEC = int(lib.BF_PROFILE_SPEC)
PROFILE_THESIS2018 = int(lib.BF_PROFILE_THESIS2018)
FRAMES = (int(lib.BF_MAV_FRAME_GLOBAL), int(lib.BF_MAV_FRAME_LOCAL_NED),
          int(lib.BF_MAV_FRAME_BODY_FRD))

HEADER_DTYPE = np.dtype([
    ("magic", "<u4"), ("version", "<u4"), ("n_sequences", "<u4"), ("n_cycles", "<u4"),
    ("seq_size", "<u4"), ("cycle_size", "<u4"), ("out_size", "<u4"), ("seed", "<u4"),
])

_CFG_FIELDS = [
    ("profile", "<i4"), ("gain", "<f4"), ("filter_sample_rate_hz", "<f4"),
    ("filter_cutoff_hz", "<f4"), ("timeout_us", "<u4"), ("fade_us", "<u4"),
    ("tilt_max_rad", "<f4"), ("thr_max", "<f4"), ("approach_gain", "<f4"),
    ("hover_thrust", "<f4"),
]
CONFIG_DTYPE = np.dtype({
    "names": [f[0] for f in _CFG_FIELDS],
    "formats": [f[1] for f in _CFG_FIELDS],
    "offsets": [ffi.offsetof("bf_avoidance_config_t", f[0]) for f in _CFG_FIELDS],
    "itemsize": ffi.sizeof("bf_avoidance_config_t"),
})
SEQ_DTYPE = np.dtype([("cfg", CONFIG_DTYPE), ("n_cycles", "<u4"), ("seq_id", "<u4")])
CYCLE_DTYPE = np.dtype([
    ("msg", OBSTACLE_MSG_DTYPE), ("now_us", "<u8"), ("yaw_rad", "<f4"),
    ("vel_ned", "<f4", (3,)), ("thrust_sp_ned", "<f4", (3,)), ("opts", "<u4"),
])
OUT_DTYPE = np.dtype([
    ("time_us", "<u8"), ("init_status", "<i4"), ("ingest_status", "<i4"),
    ("thrust_status", "<i4"), ("apply_status", "<i4"), ("thrust_ne", "<f4", (2,)),
    ("thrust_sp_out_ned", "<f4", (3,)), ("desired_thrust_ned", "<f4", (3,)),
    ("lowest_distance_m", "<f4"), ("lowest_distance_filtered_m", "<f4"),
    ("avoidance_thrust_ne", "<f4", (2,)), ("thrust_sp_ne", "<f4", (2,)),
    ("obstacle_bearing_rad", "<f4"), ("last_status", "<i4"), ("valid_count", "<u4"),
    ("flags", "<u4"),
])
N_KINDS = 3  # BF_XV_N_KINDS: no ingest, ingest, ingest that rebuilt the direction table
KIND_NAMES = ("no_ingest", "ingest", "rebuild")
STATS_DTYPE = np.dtype([
    ("magic", "<u4"), ("n_measured", "<u4"), ("ticks", "<u8", (2, N_KINDS)),
    ("n", "<u4", (2, N_KINDS)), ("max_ticks", "<u4", (2, N_KINDS)),
    ("calib_loop_insns", "<u4"), ("calib_loop_ticks", "<u4"), ("empty_ticks", "<u8"),
    ("empty_n", "<u4"), ("reserved", "<u4"),
])
# The C side asserts the same sizes (bf_xv.h); the runner also checks them in the header.
assert (HEADER_DTYPE.itemsize, SEQ_DTYPE.itemsize, CYCLE_DTYPE.itemsize,
        OUT_DTYPE.itemsize, STATS_DTYPE.itemsize) == (32, 48, 208, 96, 128)


@dataclass
class VectorSet:
    """Sequences and their cycles, in file order.

    Attributes:
        seqs: (n_sequences,) SEQ_DTYPE; seqs["n_cycles"] gives each sequence's length.
        cycles: (n_cycles,) CYCLE_DTYPE, sequence after sequence.
        seed: generator seed (0 for hand-made sets).
    """

    seqs: np.ndarray
    cycles: np.ndarray
    seed: int = 0

    def __post_init__(self) -> None:
        if int(self.seqs["n_cycles"].sum()) != len(self.cycles):
            raise CrossCheckError("vector set: sequence lengths do not add up to the cycles")

    @property
    def starts(self) -> npt.NDArray[np.int64]:
        """Index of each sequence's first cycle."""
        lengths = self.seqs["n_cycles"].astype(np.int64)
        return np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)

    def sequence_of(self, cycle: int) -> int:
        """Sequence index of a cycle index."""
        return int(np.searchsorted(self.starts, cycle, side="right") - 1)

    def prefix(self, seq: int, upto_cycle: int) -> "VectorSet":
        """Sequence ``seq`` alone, cut after global cycle index ``upto_cycle`` (for replays)."""
        start = int(self.starts[seq])
        s = self.seqs[seq : seq + 1].copy()
        s["n_cycles"] = upto_cycle - start + 1
        return VectorSet(seqs=s, cycles=self.cycles[start : upto_cycle + 1].copy(),
                         seed=self.seed)

    def header(self) -> np.ndarray:
        h = np.zeros((), HEADER_DTYPE)
        h["magic"], h["version"] = MAGIC, VERSION
        h["n_sequences"], h["n_cycles"] = len(self.seqs), len(self.cycles)
        h["seq_size"], h["cycle_size"] = SEQ_DTYPE.itemsize, CYCLE_DTYPE.itemsize
        h["out_size"], h["seed"] = OUT_DTYPE.itemsize, self.seed & 0xFFFFFFFF
        return h

    def to_bytes(self) -> bytes:
        parts = [self.header().tobytes()]
        for s, start in zip(self.seqs, self.starts):
            parts.append(s.tobytes())
            parts.append(self.cycles[start : start + int(s["n_cycles"])].tobytes())
        return b"".join(parts)

    def write(self, path: Path) -> Path:
        path.write_bytes(self.to_bytes())
        return path

    @classmethod
    def read(cls, path: Path) -> "VectorSet":
        """Read a vector file written by :meth:`write`."""
        raw = Path(path).read_bytes()
        h = np.frombuffer(raw, HEADER_DTYPE, count=1)[0]
        if int(h["magic"]) != MAGIC or int(h["cycle_size"]) != CYCLE_DTYPE.itemsize:
            raise CrossCheckError(f"{path}: not a version-{VERSION} cross-check vector file")
        pos, seqs, chunks = HEADER_DTYPE.itemsize, [], []
        for _ in range(int(h["n_sequences"])):
            s = np.frombuffer(raw, SEQ_DTYPE, count=1, offset=pos)
            pos += SEQ_DTYPE.itemsize
            n = int(s[0]["n_cycles"])
            chunks.append(np.frombuffer(raw, CYCLE_DTYPE, count=n, offset=pos))
            pos += n * CYCLE_DTYPE.itemsize
            seqs.append(s)
        return cls(seqs=np.concatenate(seqs).copy(), cycles=np.concatenate(chunks).copy(),
                   seed=int(h["seed"]))


@dataclass
class RunOutput:
    """Outputs of one run: one OUT_DTYPE row per cycle, plus the run's timing stats."""

    out: np.ndarray
    stats: np.ndarray


def parse_output(raw: bytes, vs: VectorSet, source: str) -> RunOutput:
    """Check and split an output file written by the runner."""
    want = HEADER_DTYPE.itemsize + len(vs.cycles) * OUT_DTYPE.itemsize + STATS_DTYPE.itemsize
    if len(raw) != want:
        raise CrossCheckError(f"{source}: output has {len(raw)} bytes, expected {want}")
    h = np.frombuffer(raw, HEADER_DTYPE, count=1)[0]
    if int(h["magic"]) != OUT_MAGIC or int(h["n_cycles"]) != len(vs.cycles):
        raise CrossCheckError(f"{source}: output header does not match the vector file")
    out = np.frombuffer(raw, OUT_DTYPE, count=len(vs.cycles), offset=HEADER_DTYPE.itemsize)
    stats = np.frombuffer(raw, STATS_DTYPE, count=1, offset=want - STATS_DTYPE.itemsize)[0]
    if int(stats["magic"]) != OUT_MAGIC:
        raise CrossCheckError(f"{source}: output trailer missing")
    return RunOutput(out=out.copy(), stats=stats.copy())


# --------------------------------------------------------------------------- generation


def _f32(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float32)


def _pick(rng: np.random.Generator, n: int, choices: list[Any], p: list[float]) -> np.ndarray:
    return np.asarray(choices)[rng.choice(len(choices), size=n, p=p)]


def _configs(rng: np.random.Generator, n: int) -> np.ndarray:
    cfg = np.zeros(n, CONFIG_DTYPE)
    cfg["profile"] = np.where(rng.random(n) < 0.3, PROFILE_THESIS2018, PROFILE_SPEC)
    gain = _f32(rng.uniform(0.0, 2.0, n))
    g = rng.random(n)
    gain[g < 0.4] = 1.0
    gain[(g >= 0.4) & (g < 0.45)] = 0.0
    gain[(g >= 0.45) & (g < 0.5)] = 100.0
    cfg["gain"] = gain
    rate = _f32(_pick(rng, n, [10.0, 20.0, 50.0, -1.0], [0.2, 0.4, 0.2, 0.2]))
    rate = np.where(rate < 0, _f32(rng.uniform(5.0, 100.0, n)), rate)
    cfg["filter_sample_rate_hz"] = rate
    cut = _f32(rate * _f32(rng.uniform(0.01, 0.49, n)))
    cfg["filter_cutoff_hz"] = np.where(rng.random(n) < 0.5, np.float32(0.0), cut)
    timeout = _pick(rng, n, [100000, 500000, 1000000, -1], [0.2, 0.4, 0.2, 0.2])
    cfg["timeout_us"] = np.where(timeout < 0, rng.integers(1, 3_000_000, n), timeout)
    fade = _pick(rng, n, [0, 200000, 1000000, -1], [0.2, 0.4, 0.2, 0.2])
    cfg["fade_us"] = np.where(fade < 0, rng.integers(0, 2**32, n, dtype=np.uint64), fade)
    cfg["tilt_max_rad"] = _f32(rng.uniform(0.2, 1.5, n))
    cfg["thr_max"] = np.where(rng.random(n) < 0.5, np.float32(1.0),
                              _f32(rng.uniform(0.5, 1.0, n)))
    cfg["approach_gain"] = np.where(rng.random(n) < 0.5, np.float32(0.0),
                                    _f32(rng.uniform(0.0, 2.0, n)))
    cfg["hover_thrust"] = _f32(rng.uniform(0.2, 0.8, n))
    return cfg


def _break_configs(rng: np.random.Generator, cfg: np.ndarray) -> None:
    """Make every config invalid in one field (init status codes)."""
    kind = rng.integers(0, 8, len(cfg))
    nyq = cfg["filter_sample_rate_hz"] * np.float32(0.5)
    cfg["profile"] = np.where(kind == 0, 2, cfg["profile"])
    cfg["gain"] = np.where(kind == 1, np.float32(-1.0), cfg["gain"])
    cfg["filter_cutoff_hz"] = np.where(kind == 2, nyq, cfg["filter_cutoff_hz"])
    cfg["timeout_us"] = np.where(kind == 3, 0, cfg["timeout_us"])
    cfg["tilt_max_rad"] = np.where(kind == 4, np.float32(1.58), cfg["tilt_max_rad"])
    cfg["thr_max"] = np.where(kind == 5, np.float32(0.0), cfg["thr_max"])
    cfg["approach_gain"] = np.where(kind == 6, np.float32(-1.0), cfg["approach_gain"])
    cfg["hover_thrust"] = np.where(kind == 7, np.float32(0.0), cfg["hover_thrust"])


def _geometry(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """Per-sequence scan geometry (frame, increments, offset, range, element count)."""
    inc = rng.integers(1, 61, n).astype(np.uint8)
    mode = rng.random(n)
    inc_f = np.where(rng.random(n) < 0.5, 1.0, -1.0) * rng.uniform(0.5, 20.0, n)
    inc_f = np.where(rng.random(n) < 0.1, rng.uniform(-360.0, 360.0, n), inc_f)
    inc_f = _f32(np.where(mode < 0.4, 0.0, inc_f))  # 40 %: integer increment only
    offset = rng.uniform(-360.0, 360.0, n)
    o = rng.random(n)
    offset[o < 0.2] = 0.0
    offset[(o >= 0.2) & (o < 0.3)] = rng.uniform(-1e4, 1e4, n)[(o >= 0.2) & (o < 0.3)]
    mn = rng.integers(0, 100, n)
    mx = rng.integers(200, 10000, n)
    m = rng.random(n)
    mx[m < 0.02] = 65535
    mx[(m >= 0.02) & (m < 0.04)] = 65534
    return {
        "frame": np.asarray(FRAMES)[rng.integers(0, 3, n)].astype(np.uint8),
        "increment_deg": inc,
        "increment_f_deg": inc_f,
        "angle_offset_deg": _f32(offset),
        "min_distance_cm": mn.astype(np.uint16),
        "max_distance_cm": mx.astype(np.uint16),
        "n_used": np.where(rng.random(n) < 0.5, N_EL, rng.integers(1, N_EL + 1, n)),
        "p_obstacle": np.where(rng.random(n) < 0.15, 0.0, rng.uniform(0.02, 0.6, n)),
    }


def _distances(rng: np.random.Generator, mn: np.ndarray, mx: np.ndarray, n_used: np.ndarray,
               p_obstacle: np.ndarray) -> np.ndarray:
    """(n, 72) distances mixing every reading class the spec defines.

    Each scan has a "scene" distance fraction f: valid readings fall in
    [f * max, max], so the nearest reading (and with it the repulsive
    magnitude) ranges from touching to far away across scans.
    """
    n = len(mn)
    mn64, mx64 = mn.astype(np.int64)[:, None], mx.astype(np.int64)[:, None]
    lo = np.maximum(mn64, 1)
    f = np.where(rng.random(n) < 0.7, rng.uniform(0.4, 1.0, n), rng.uniform(0.0, 0.4, n))[:, None]
    near = lo + np.floor(f * (mx64 - lo)).astype(np.int64)
    valid = near + np.floor(rng.random((n, N_EL)) * (mx64 - near + 1)).astype(np.int64)
    d = np.minimum(mx64 + 1, UNUSED) * np.ones((n, N_EL), np.int64)  # no obstacle
    d = np.where(rng.random((n, N_EL)) < p_obstacle[:, None], valid, d)
    c = rng.random((n, N_EL))
    rare = (rng.random(n) < 0.3)[:, None]  # the special readings appear in 30 % of scans
    d = np.where(rare & (c < 0.005), 0, d)                                      # touching
    d = np.where(rare & (c >= 0.005) & (c < 0.02), np.maximum(mn64 - 1, 0), d)  # below min
    d = np.where(rare & (c >= 0.02) & (c < 0.03), mn64, d)                      # exactly min
    d = np.where(rare & (c >= 0.03) & (c < 0.04), mx64, d)                      # exactly max
    above = np.minimum(mx64 + 2 + (c * 1e4).astype(np.int64), UNUSED)
    d = np.where(rare & (c >= 0.04) & (c < 0.05), above, d)                     # far above max
    d = np.where(rare & (c >= 0.05) & (c < 0.06), UNUSED, d)                    # unknown
    d = np.where(np.arange(N_EL)[None, :] >= n_used[:, None], UNUSED, d)
    return d.astype(np.uint16)


def _times(rng: np.random.Generator, lengths: np.ndarray) -> np.ndarray:
    """Receive times: control period, jitter, gaps (timeouts), rare steps back in time."""
    n_seq, n = len(lengths), int(lengths.sum())
    seq = np.repeat(np.arange(n_seq), lengths)
    period = rng.integers(2_000, 50_000, n_seq)[seq]
    dt = period + rng.integers(-500, 501, n)
    g = rng.random(n)
    dt = np.where(g < 0.02, rng.integers(100_000, 3_000_000, n), dt)
    dt = np.where(g > 0.998, rng.integers(10_000_000, 2_000_000_000, n), dt)  # long outages
    dt = np.where((g >= 0.02) & (g < 0.025), -rng.integers(1, 200_000, n), dt)  # backwards
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    dt[starts] = 0
    base = rng.integers(10_000_000, 2**52, n_seq)
    big = rng.random(n_seq) < 0.05
    base[big] = rng.integers(2**62, 2**63 - 2**40, int(big.sum()))  # exercise 64-bit ages
    t = np.cumsum(dt.astype(np.int64))
    t = t - np.repeat(t[starts], lengths) + base[seq]
    return t.astype(np.uint64)


def _break_messages(rng: np.random.Generator, msg: np.ndarray, mask: np.ndarray) -> None:
    """Make the masked messages invalid in one field each (ingest status codes)."""
    idx = np.flatnonzero(mask)
    kind = rng.integers(0, 9, len(idx))
    sub = msg[idx]
    sub["frame"] = np.where(kind == 0, rng.choice([2, 7, 11, 13, 255], len(idx)), sub["frame"])
    both0 = kind == 1
    sub["increment_deg"] = np.where(both0, 0, sub["increment_deg"])
    sub["increment_f_deg"] = np.where(both0, np.float32(0.0), sub["increment_f_deg"])
    sub["increment_f_deg"] = np.where(kind == 2, _f32(rng.choice([360.5, -361.0, 1e9], len(idx))),
                                      sub["increment_f_deg"])
    sub["increment_f_deg"] = np.where(kind == 3, np.float32(np.nan), sub["increment_f_deg"])
    sub["angle_offset_deg"] = np.where(kind == 4, _f32(rng.choice([np.inf, -np.inf, np.nan],
                                                                   len(idx))),
                                       sub["angle_offset_deg"])
    sub["angle_offset_deg"] = np.where(kind == 5, _f32(rng.choice([1.5e6, -2e6], len(idx))),
                                       sub["angle_offset_deg"])
    sub["max_distance_cm"] = np.where(kind == 6, 0, sub["max_distance_cm"])
    gt = kind == 7
    sub["min_distance_cm"] = np.where(gt, np.minimum(sub["max_distance_cm"].astype(np.int64) + 1,
                                                     65535), sub["min_distance_cm"])
    sub["max_distance_cm"] = np.where(gt & (sub["max_distance_cm"] == 65535), 65534,
                                      sub["max_distance_cm"])
    sub["angle_offset_deg"] = np.where(kind == 8, np.float32(1e6), sub["angle_offset_deg"])
    msg[idx] = sub


def _bad_values(rng: np.random.Generator, n: int) -> np.ndarray:
    return _f32(rng.choice([np.nan, np.inf, -np.inf, 1000.5, -2e6], n))


def _cycles(rng: np.random.Generator, lengths: np.ndarray, geo: dict[str, np.ndarray],
            profile: np.ndarray) -> np.ndarray:
    n_seq, n = len(lengths), int(lengths.sum())
    seq = np.repeat(np.arange(n_seq), lengths)
    pos = np.arange(n) - np.repeat(np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
    c = np.zeros(n, CYCLE_DTYPE)
    msg = c["msg"]
    for key in ("frame", "increment_deg", "increment_f_deg", "angle_offset_deg",
                "min_distance_cm", "max_distance_cm"):
        msg[key] = geo[key][seq]
    # Geometry blips: a few scans with another offset / increment (table rebuilds).
    blip = rng.random(n) < 0.03
    msg["angle_offset_deg"] = np.where(blip, _f32(rng.uniform(-720, 720, n)),
                                       msg["angle_offset_deg"])
    blip2 = rng.random(n) < 0.01
    msg["increment_f_deg"] = np.where(blip2, _f32(rng.uniform(-30, 30, n)), msg["increment_f_deg"])
    msg["distances_cm"] = _distances(rng, msg["min_distance_cm"], msg["max_distance_cm"],
                                     geo["n_used"][seq], geo["p_obstacle"][seq])
    msg["time_usec"] = rng.integers(0, 2**63, n, dtype=np.uint64)
    msg["sensor_type"] = rng.integers(0, 5, n)
    _break_messages(rng, msg, rng.random(n) < 0.02)
    c["msg"] = msg
    c["now_us"] = _times(rng, lengths)
    yaw = _f32(rng.uniform(-math.pi, math.pi, n))
    y = rng.random(n)
    yaw = np.where(y < 0.03, _f32(rng.uniform(-1e5, 1e5, n)), yaw)
    yaw = np.where(y > 0.995, _bad_values(rng, n), yaw)
    c["yaw_rad"] = yaw
    vel = _f32(rng.normal(0.0, 3.0, (n, 3)))
    vel = np.where((rng.random(n) < 0.005)[:, None] & (rng.random((n, 3)) < 0.5),
                   _bad_values(rng, n)[:, None], vel)
    c["vel_ned"] = vel
    sp = np.stack([rng.normal(0.0, 0.1, n), rng.normal(0.0, 0.1, n),
                   rng.uniform(-0.8, -0.3, n)], axis=1)
    big = rng.random(n) < 0.05
    sp[big, :2] = rng.uniform(-5.0, 5.0, (int(big.sum()), 2))
    sp[rng.random(n) < 0.02, 2] = 0.0  # no vertical thrust: tilt limit 0
    sp = _f32(sp)
    sp = np.where((rng.random(n) < 0.005)[:, None] & (rng.random((n, 3)) < 0.5),
                  _bad_values(rng, n)[:, None], sp)
    c["thrust_sp_ned"] = sp
    # Scans slower than the control loop, and dropout blocks (stale data, fades).
    every = rng.choice([1, 1, 1, 2, 4], n_seq)[seq]
    skip = (pos % every) != 0
    d_start = np.where(rng.random(n_seq) < 0.3, 0, rng.integers(0, np.maximum(lengths, 1), n_seq))
    d_len = np.where(rng.random(n_seq) < 0.3, rng.integers(1, np.maximum(lengths // 2, 2)), 0)
    skip |= (pos >= d_start[seq]) & (pos < d_start[seq] + d_len[seq])
    opts = np.where(skip, OPT_NO_INGEST, 0)
    opts |= np.where(rng.random(n) < 0.1, OPT_NO_VEL, 0)
    c["opts"] = opts.astype(np.uint32)
    return c


def generate(n_vectors: int, seed: int = 1, min_len: int = 16, max_len: int = 256) -> VectorSet:
    """Deterministic vector set with at least ``n_vectors`` cycles on valid configurations.

    About 1 % extra short sequences carry an invalid configuration (init status codes).
    Covers both profiles, frames 0/1/12, signed increment_f, angle offsets, the filter on
    and off, timeouts and fades, saturation, and every rejection path of the API.
    """
    if n_vectors < 1:
        raise ValueError("n_vectors: must be >= 1")
    rng = np.random.default_rng(seed)
    lengths = rng.integers(min_len, max_len + 1, n_vectors // min_len + 2)
    k = int(np.searchsorted(np.cumsum(lengths), n_vectors)) + 1
    lengths = lengths[:k]
    lengths[-1] -= int(lengths.sum()) - n_vectors
    n_bad = max(1, k // 100)
    lengths = np.concatenate([lengths, rng.integers(1, 5, n_bad)])
    cfg = _configs(rng, len(lengths))
    bad_cfg = cfg[k:]
    _break_configs(rng, bad_cfg)
    cfg[k:] = bad_cfg
    order = rng.permutation(len(lengths))
    lengths, cfg = lengths[order], cfg[order]
    seqs = np.zeros(len(lengths), SEQ_DTYPE)
    seqs["cfg"] = cfg
    seqs["n_cycles"] = lengths
    seqs["seq_id"] = np.arange(len(lengths))
    geo = _geometry(rng, len(lengths))
    cycles = _cycles(rng, lengths.astype(np.int64), geo, cfg["profile"])
    return VectorSet(seqs=seqs, cycles=cycles, seed=seed)


# --------------------------------------------------------------------------- replay text


def _jsonable(v: np.ndarray | np.generic) -> Any:
    arr = np.asarray(v)
    if arr.dtype.kind == "f":
        # float32 exactly, as hex (round-trips) and as a readable decimal
        vals = [{"hex": float(x).hex(), "bits": f"0x{int(b):08x}", "value": repr(float(x))}
                for x, b in zip(arr.ravel(), arr.astype(np.float32).ravel().view(np.uint32))]
        return vals[0] if arr.ndim == 0 else vals
    if arr.ndim == 0:
        return int(arr)
    return [int(x) for x in arr.ravel()]


def record_to_dict(rec: np.void | np.ndarray) -> dict[str, Any]:
    """A structured record as a JSON-able dict (floats exact, as hex and bit patterns)."""
    out: dict[str, Any] = {}
    names = rec.dtype.names or ()
    for name in names:
        val = rec[name]
        out[name] = record_to_dict(val) if val.dtype.names else _jsonable(val)
    return out


def describe_cycle(vs: VectorSet, cycle: int) -> str:
    """Replayable text of one cycle and its sequence configuration (JSON)."""
    seq = vs.sequence_of(cycle)
    doc = {
        "sequence": seq,
        "cycle_in_sequence": cycle - int(vs.starts[seq]),
        "config": record_to_dict(vs.seqs[seq]["cfg"]),
        "cycle": record_to_dict(vs.cycles[cycle]),
    }
    return json.dumps(doc, indent=1)
