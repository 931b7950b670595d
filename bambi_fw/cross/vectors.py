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
from bambi_fw.cross import scenes
from bambi_fw.cross.errors import CrossCheckError

MAGIC = 0x56584642  # "BFXV", BF_XV_MAGIC
OUT_MAGIC = 0x4F584642  # "BFXO", BF_XV_OUT_MAGIC
VERSION = 3  # BF_XV_VERSION
OPT_NO_INGEST = 1
OPT_NO_VEL = 2
NOT_CALLED = 0x7FFFFFFF  # BF_XV_NOT_CALLED
FILL_BITS = 0x7FC0BEEF  # BF_XV_FILL_BITS

N_EL = int(lib.BF_OBSTACLE_MAX_ELEMENTS)
UNUSED = int(lib.BF_OBSTACLE_UNUSED)
PROFILE_SPEC = int(lib.BF_PROFILE_SPEC)
PROFILE_THESIS2018 = int(lib.BF_PROFILE_THESIS2018)
PROFILE_EQ2018 = int(lib.BF_PROFILE_EQ2018)
#: profile names indexed by bf_profile_t (the order of the timing statistics)
PROFILE_NAMES = ("spec", "thesis2018", "eq2018")
assert [PROFILE_SPEC, PROFILE_THESIS2018, PROFILE_EQ2018] == [0, 1, 2]
FLAG_BRAKING = int(lib.BF_AVOIDANCE_FLAG_BRAKING)
FRAMES = (int(lib.BF_MAV_FRAME_GLOBAL), int(lib.BF_MAV_FRAME_LOCAL_NED),
          int(lib.BF_MAV_FRAME_BODY_FRD))

HEADER_DTYPE = np.dtype([
    ("magic", "<u4"), ("version", "<u4"), ("n_sequences", "<u4"), ("n_cycles", "<u4"),
    ("seq_size", "<u4"), ("cycle_size", "<u4"), ("out_size", "<u4"), ("seed", "<u4"),
])

_CFG_FIELDS = [
    ("profile", "<i4"), ("gain", "<f4"), ("repulsion_range_m", "<f4"), ("filter_sample_rate_hz", "<f4"),
    ("filter_cutoff_hz", "<f4"), ("timeout_us", "<u4"), ("fade_us", "<u4"),
    ("tilt_max_rad", "<f4"), ("thr_max", "<f4"), ("approach_gain", "<f4"),
    ("hover_thrust", "<f4"), ("d_keep_m", "<f4"), ("delay_s", "<f4"), ("gamma_per_s", "<f4"),
    ("gamma_clear_per_s", "<f4"), ("brake_accel_frac", "<f4"), ("brake_unseen", "<i4"),
    ("dist_tau_s", "<f4"), ("hold_us", "<u4"), ("hold_travel_m", "<f4"),
]
CONFIG_DTYPE = np.dtype({
    "names": [f[0] for f in _CFG_FIELDS],
    "formats": [f[1] for f in _CFG_FIELDS],
    "offsets": [ffi.offsetof("bf_avoidance_config_t", f[0]) for f in _CFG_FIELDS],
    "itemsize": ffi.sizeof("bf_avoidance_config_t"),
})
SEQ_DTYPE = np.dtype([("cfg", CONFIG_DTYPE), ("n_cycles", "<u4"), ("seq_id", "<u4")])
CYCLE_DTYPE = np.dtype([
    ("msg", OBSTACLE_MSG_DTYPE), ("now_us", "<u8"), ("thrust_dt_us", "<i8"), ("yaw_rad", "<f4"),
    ("vel_ned", "<f4", (3,)), ("thrust_sp_ned", "<f4", (3,)), ("opts", "<u4"),
])
OUT_DTYPE = np.dtype([
    ("time_us", "<u8"), ("init_status", "<i4"), ("ingest_status", "<i4"),
    ("thrust_status", "<i4"), ("apply_status", "<i4"), ("thrust_ne", "<f4", (2,)),
    ("thrust_sp_out_ned", "<f4", (3,)), ("desired_thrust_ned", "<f4", (3,)),
    ("lowest_distance_m", "<f4"), ("lowest_distance_filtered_m", "<f4"),
    ("avoidance_thrust_ne", "<f4", (2,)), ("brake_thrust_ne", "<f4", (2,)),
    ("brake_margin_m", "<f4"), ("thrust_sp_ne", "<f4", (2,)),
    ("obstacle_bearing_rad", "<f4"), ("last_status", "<i4"), ("valid_count", "<u4"),
    ("flags", "<u4"), ("reserved", "<u4"),
])
N_KINDS = 3  # BF_XV_N_KINDS: no ingest, ingest, ingest that rebuilt the direction table
KIND_NAMES = ("no_ingest", "ingest", "rebuild")
N_PROFILES = 3  # BF_XV_N_PROFILES
N_BRAKE = 2  # BF_XV_N_BRAKE: the braking layer did not / did act
CALL_NAMES = ("ingest", "thrust", "apply")  # BF_XV_CALL_*
STATS_DTYPE = np.dtype([
    ("magic", "<u4"), ("n_measured", "<u4"),
    ("ticks", "<u8", (N_PROFILES, N_KINDS, N_BRAKE, len(CALL_NAMES))),
    ("n", "<u4", (N_PROFILES, N_KINDS, N_BRAKE)),
    ("max_ticks", "<u4", (N_PROFILES, N_KINDS, N_BRAKE)),
    ("calib_loop_insns", "<u4"), ("calib_loop_ticks", "<u4"), ("empty_ticks", "<u8"),
    ("empty_n", "<u4"), ("reserved", "<u4"),
])
# The C side asserts the same sizes (bf_xv.h); the runner also checks them in the header.
assert (HEADER_DTYPE.itemsize, SEQ_DTYPE.itemsize, CYCLE_DTYPE.itemsize,
        OUT_DTYPE.itemsize, STATS_DTYPE.itemsize) == (32, 88, 216, 112, 608)


@dataclass
class VectorSet:
    """Sequences and their cycles, in file order.

    Attributes:
        seqs: (n_sequences,) SEQ_DTYPE; seqs["n_cycles"] gives each sequence's length.
        cycles: (n_cycles,) CYCLE_DTYPE, sequence after sequence.
        seed: generator seed (0 for hand-made sets).
        scene: per sequence, the approach scene it was generated as (not in the file).
    """

    seqs: np.ndarray
    cycles: np.ndarray
    seed: int = 0
    #: per sequence, its approach scene (index into scenes.SCENE_KINDS; -1 random scans);
    #: None for sets read from a file (the file does not carry it)
    scene: np.ndarray | None = None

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
                         seed=self.seed,
                         scene=None if self.scene is None else self.scene[seq : seq + 1].copy())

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
        if (int(h["magic"]) != MAGIC or int(h["version"]) != VERSION
                or int(h["cycle_size"]) != CYCLE_DTYPE.itemsize
                or int(h["seq_size"]) != SEQ_DTYPE.itemsize):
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


#: sequence profile mix: spec, thesis2018, eq2018
PROFILE_SHARES = (0.5, 0.25, 0.25)


def _mix(rng: np.random.Generator, n: int, default: float, lo: float, hi: float,
         edges: tuple[float, ...] = ()) -> np.ndarray:
    """float32 values: 40 % the default, 10 % the given edge values, else uniform [lo, hi]."""
    x = rng.uniform(lo, hi, n)
    u = rng.random(n)
    x[u < 0.4] = default
    if edges:
        pick = (u >= 0.4) & (u < 0.5)
        x[pick] = np.asarray(edges)[rng.integers(0, len(edges), int(pick.sum()))]
    return _f32(x)


def _configs(rng: np.random.Generator, n: int) -> np.ndarray:
    cfg = np.zeros(n, CONFIG_DTYPE)
    cfg["profile"] = rng.choice([PROFILE_SPEC, PROFILE_THESIS2018, PROFILE_EQ2018], size=n,
                                p=PROFILE_SHARES)
    gain = _f32(rng.uniform(0.0, 2.0, n))
    g = rng.random(n)
    gain[g < 0.3] = 1.0
    gain[(g >= 0.3) & (g < 0.5)] = 0.0  # the spec default: braking alone
    gain[(g >= 0.5) & (g < 0.55)] = 100.0
    cfg["gain"] = gain
    # 0: the scan's max_distance (the default); else a shorter (or longer) repulsion range
    rng_m = _f32(rng.uniform(0.5, 30.0, n))
    r = rng.random(n)
    rng_m[r < 0.6] = 0.0
    rng_m[(r >= 0.6) & (r < 0.65)] = 655.0
    cfg["repulsion_range_m"] = rng_m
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
    thr = np.where(rng.random(n) < 0.5, np.float32(1.0), _f32(rng.uniform(0.5, 1.0, n)))
    cfg["thr_max"] = thr
    cfg["approach_gain"] = np.where(rng.random(n) < 0.5, np.float32(0.0),
                                    _f32(rng.uniform(0.0, 2.0, n)))
    # spec brakes with the thrust above hover: hover < thr_max there (BF_ERR_CONFIG_BRAKE
    # otherwise); the other profiles also get hover == thr_max now and then
    hover = _f32(thr * _f32(rng.uniform(0.2, 0.95, n)))
    hover = np.where((rng.random(n) < 0.3) & (thr > 0.5), np.float32(0.5), hover)
    at_max = (rng.random(n) < 0.1) & (cfg["profile"] != PROFILE_SPEC)
    cfg["hover_thrust"] = np.where(at_max, thr, hover)
    cfg["d_keep_m"] = _mix(rng, n, 1.0, 0.0, 3.0, (0.0, 20.0, 5.0, 10.0))
    cfg["delay_s"] = _mix(rng, n, 0.4, 0.0, 1.0, (0.0, 1e-3, 5.0, 2.0))
    cfg["gamma_per_s"] = _mix(rng, n, 1.5, 0.1, 10.0, (1e-3, 100.0, 30.0))
    cfg["gamma_clear_per_s"] = _mix(rng, n, 4.0, 0.1, 10.0, (1e-3, 100.0))
    cfg["brake_accel_frac"] = _mix(rng, n, 0.7, 0.05, 1.0, (1.0, 1e-3))
    cfg["brake_unseen"] = (rng.random(n) < 0.5).astype(np.int32)
    # the disturbance observer: on (default 0.5 s) or off (0) in a third
    cfg["dist_tau_s"] = np.where(rng.random(n) < 0.35, np.float32(0.0),
                                 _mix(rng, n, 0.5, 0.01, 3.0, (1e-3, 10.0)))
    return cfg


def _holds(rng: np.random.Generator, cfg: np.ndarray, valid: np.ndarray) -> None:
    """The hold: off in a third of the valid configurations, else from a scan period to its
    5 s limit, with travel limits from 0 to 20 m (the default 0.5 m in a third). Drawn
    last, from its own stream, so that it leaves every other draw as it was before the
    hold existed."""
    n = len(cfg)
    hold = _pick(rng, n, [0, 300000, 1000000, 5000000, -1], [0.35, 0.1, 0.3, 0.05, 0.2])
    hold = np.where(hold < 0, rng.integers(1, 5_000_001, n), hold)
    cfg["hold_us"] = np.where(valid, hold, cfg["hold_us"])
    travel = _mix(rng, n, 0.5, 0.05, 5.0, (0.0, 20.0))
    cfg["hold_travel_m"] = np.where(valid, travel, cfg["hold_travel_m"])


#: invalid configurations, one field each: (field, values, the profile forced or None)
_BAD_CONFIGS: tuple[tuple[str, tuple[float, ...], int | None], ...] = (
    ("profile", (3.0, -1.0), None),                                   # BF_ERR_CONFIG_PROFILE
    ("gain", (-1.0, 100.5, float("nan")), None),                      # BF_ERR_CONFIG_GAIN
    ("repulsion_range_m", (-0.5, 655.5, float("nan")), None),         # BF_ERR_CONFIG_GAIN
    ("filter_cutoff_hz", (-1.0,), None),                              # BF_ERR_CONFIG_FILTER
    ("filter_nyquist", (), None),                                     # BF_ERR_CONFIG_FILTER
    ("timeout_us", (0.0,), None),                                     # BF_ERR_CONFIG_TIMEOUT
    ("tilt_max_rad", (1.58, 0.0, -0.1), None),                        # BF_ERR_CONFIG_TILT
    ("thr_max", (0.0, 1.01), None),                                   # BF_ERR_CONFIG_THR_MAX
    ("approach_gain", (-1.0, 101.0), None),                           # BF_ERR_CONFIG_APPROACH
    ("hover_thrust", (0.0, -0.5, 1.5), None),                         # BF_ERR_CONFIG_APPROACH
    ("d_keep_m", (-0.01, 20.01, float("nan")), None),                 # BF_ERR_CONFIG_BRAKE ...
    ("delay_s", (-1e-3, 5.01, float("inf")), None),
    ("gamma_per_s", (0.0, -1.0), None),
    ("gamma_per_s", (100.01, float("nan")), None),
    ("gamma_clear_per_s", (0.0, -2.0, 100.5, float("inf")), None),
    ("brake_accel_frac", (0.0, 1.001, float("nan")), None),
    ("brake_unseen", (2.0, -1.0), None),
    ("dist_tau_s", (-0.1, 10.5, float("inf")), None),
    ("hover_at_thr_max", (), PROFILE_SPEC),                           # spec: nothing to brake with
)


def _break_configs(rng: np.random.Generator, cfg: np.ndarray) -> None:
    """Make every config invalid in one field, cycling through _BAD_CONFIGS so every
    set has each kind (init status codes, BF_ERR_CONFIG_BRAKE variants included)."""
    for i in range(len(cfg)):
        name, values, profile = _BAD_CONFIGS[i % len(_BAD_CONFIGS)]
        c = cfg[i : i + 1]
        if profile is not None:
            c["profile"] = profile
        if name == "filter_nyquist":
            c["filter_cutoff_hz"] = c["filter_sample_rate_hz"] * np.float32(0.5)
        elif name == "hover_at_thr_max":
            c["hover_thrust"] = c["thr_max"] * np.float32(rng.choice([1.0, 1.2]))
            c["hover_thrust"] = np.minimum(c["hover_thrust"], np.float32(1.0))
        else:
            c[name] = values[int(rng.integers(0, len(values)))]
        cfg[i : i + 1] = c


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
    dt = np.where((g >= 0.02) & (g < 0.03), -rng.integers(1, 100_000, n), dt)  # backwards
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


#: share of spec / eq2018 sequences flown as an approach scene (bambi_fw.cross.scenes)
SCENE_SHARE = {PROFILE_SPEC: 0.6, PROFILE_EQ2018: 0.4}
#: share of sequences whose thrust/apply calls run at their own time (now_us + thrust_dt_us)
THRUST_DT_SHARE = 0.1


def _thrust_dt(rng: np.random.Generator, lengths: np.ndarray) -> np.ndarray:
    """Per cycle thrust time offset, us: 0 except in THRUST_DT_SHARE of the sequences,
    where the control loop runs late (+, an older scan) or early (-, before the scan
    just ingested: BF_ERR_THRUST_TIME)."""
    n_seq, n = len(lengths), int(lengths.sum())
    seq = np.repeat(np.arange(n_seq), lengths)
    on = (rng.random(n_seq) < THRUST_DT_SHARE)[seq]
    u = rng.random(n)
    dt = np.where(u < 0.2, rng.integers(1, 100_000, n), 0)
    dt = np.where(u > 0.9, -rng.integers(1, 50_000, n), dt)
    return np.where(on, dt, 0).astype(np.int64)


def _random_cycles(rng: np.random.Generator, lengths: np.ndarray,
                   geo: dict[str, np.ndarray]) -> np.ndarray:
    """Random scans, yaws, velocities and setpoints (every reading class, no scene)."""
    n = int(lengths.sum())
    seq = np.repeat(np.arange(len(lengths)), lengths)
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
    c["msg"] = msg
    yaw = _f32(rng.uniform(-math.pi, math.pi, n))
    yaw = np.where(rng.random(n) < 0.03, _f32(rng.uniform(-1e5, 1e5, n)), yaw)
    c["yaw_rad"] = yaw
    c["vel_ned"] = _f32(rng.normal(0.0, 3.0, (n, 3)))
    sp = np.stack([rng.normal(0.0, 0.1, n), rng.normal(0.0, 0.1, n),
                   rng.uniform(-0.8, -0.3, n)], axis=1)
    big = rng.random(n) < 0.05
    sp[big, :2] = rng.uniform(-5.0, 5.0, (int(big.sum()), 2))
    sp[rng.random(n) < 0.02, 2] = 0.0  # no vertical thrust: tilt limit 0
    c["thrust_sp_ned"] = _f32(sp)
    return c


def _corrupt(rng: np.random.Generator, c: np.ndarray, clean: np.ndarray) -> None:
    """Invalid messages, yaws, velocities and setpoints here and there (rejection paths);
    velocities and setpoints only where ``clean`` is False."""
    n = len(c)
    msg = c["msg"]
    msg["time_usec"] = rng.integers(0, 2**63, n, dtype=np.uint64)
    msg["sensor_type"] = rng.integers(0, 5, n)
    _break_messages(rng, msg, rng.random(n) < 0.02)
    c["msg"] = msg
    c["yaw_rad"] = np.where(rng.random(n) > 0.995, _bad_values(rng, n), c["yaw_rad"])
    bad_vel = (rng.random(n) < 0.005) & ~clean
    c["vel_ned"] = np.where(bad_vel[:, None] & (rng.random((n, 3)) < 0.5),
                            _bad_values(rng, n)[:, None], c["vel_ned"])
    bad_sp = (rng.random(n) < 0.005) & ~clean
    c["thrust_sp_ned"] = np.where(bad_sp[:, None] & (rng.random((n, 3)) < 0.5),
                                  _bad_values(rng, n)[:, None], c["thrust_sp_ned"])


def _options(rng: np.random.Generator, lengths: np.ndarray, scene: np.ndarray,
             clean: np.ndarray) -> np.ndarray:
    """Scans slower than the control loop, dropout blocks (stale data, fades), and
    cycles without a velocity (rarer in scenes: the braking layer needs one; none where
    ``clean``)."""
    n_seq, n = len(lengths), int(lengths.sum())
    seq = np.repeat(np.arange(n_seq), lengths)
    pos = np.arange(n) - np.repeat(np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
    every = rng.choice([1, 1, 1, 2, 4], n_seq)[seq]
    skip = (pos % every) != 0
    d_start = np.where(rng.random(n_seq) < 0.3, 0, rng.integers(0, np.maximum(lengths, 1), n_seq))
    d_len = np.where(rng.random(n_seq) < 0.3, rng.integers(1, np.maximum(lengths // 2, 2)), 0)
    skip |= (pos >= d_start[seq]) & (pos < d_start[seq] + d_len[seq])
    opts = np.where(skip, OPT_NO_INGEST, 0)
    p_novel = np.where(scene[seq] >= 0, 0.03, 0.1)
    opts |= np.where((rng.random(n) < p_novel) & ~clean, OPT_NO_VEL, 0)
    return opts.astype(np.uint32)


def _scenes(rng: np.random.Generator, cfg: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Per sequence its scene (index into scenes.SCENE_KINDS, -1: random scans). Scene
    sequences mostly get a weak repulsion (gain 0 in a third: braking alone), since a
    strong one keeps the vehicle off the obstacle before the braking layer is needed;
    empty scenes mostly brake_unseen on."""
    n_seq = len(cfg)
    share = np.zeros(n_seq)
    for prof, p in SCENE_SHARE.items():
        share[cfg["profile"] == prof] = p
    kinds = rng.choice(len(scenes.SCENE_KINDS), size=n_seq, p=scenes.SCENE_SHARES)
    scene = np.where(valid & (rng.random(n_seq) < share), kinds, -1)
    u = rng.random(n_seq)
    weak = _f32(rng.uniform(0.0, 0.3, n_seq))
    gain = np.where(u < 0.35, np.float32(0.0), np.where(u < 0.7, weak, cfg["gain"]))
    cfg["gain"] = np.where(scene >= 0, gain, cfg["gain"])
    # the empty scene is about the sensor-range limit: mostly with brake_unseen on
    empty = scene == scenes.SCENE_KINDS.index("empty")
    cfg["brake_unseen"] = np.where(empty & (rng.random(n_seq) < 0.8), 1, cfg["brake_unseen"])
    return scene


def _cycles(rng: np.random.Generator, lengths: np.ndarray, geo: dict[str, np.ndarray],
            scene: np.ndarray, d_keep: np.ndarray, observer: np.ndarray) -> np.ndarray:
    """All cycles: random scans, then the approach scenes over their sequences."""
    c = _random_cycles(rng, lengths, geo)
    c["now_us"] = _times(rng, lengths)
    c["thrust_dt_us"] = _thrust_dt(rng, lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    for s in np.flatnonzero(scene >= 0):
        sl = slice(int(starts[s]), int(starts[s] + lengths[s]))
        t = c["now_us"][sl].astype(np.int64)
        period_s = float(np.median(np.diff(t))) * 1e-6 if len(t) > 1 else 0.02
        sub = c[sl].copy()
        scenes.fill_scene(rng, scenes.SCENE_KINDS[int(scene[s])], sub, max(period_s, 1e-3),
                          float(d_keep[s]))
        c[sl] = sub
    # Most sequences with the disturbance observer keep every velocity and setpoint valid:
    # the reference cannot follow its estimate through a missing or rejected input.
    seq_clean = (observer & (rng.random(len(lengths)) < 0.8))
    clean = np.repeat(seq_clean, lengths)
    c["opts"] = _options(rng, lengths, scene, clean)
    _corrupt(rng, c, clean)
    return c


def generate(n_vectors: int, seed: int = 1, min_len: int = 16, max_len: int = 256) -> VectorSet:
    """Deterministic vector set with at least ``n_vectors`` cycles on valid configurations.

    A few extra short sequences (at least one per kind in _BAD_CONFIGS) carry an invalid
    configuration (init status codes). Covers the three profiles, frames 0/1/12, signed
    increment_f, angle offsets, the filter on and off, timeouts and fades, saturation,
    approach scenes in which the braking layer acts (bambi_fw.cross.scenes), thrust calls
    at their own time, and every rejection path of the API.
    """
    if n_vectors < 1:
        raise ValueError("n_vectors: must be >= 1")
    rng = np.random.default_rng(seed)
    lengths = rng.integers(min_len, max_len + 1, n_vectors // min_len + 2)
    k = int(np.searchsorted(np.cumsum(lengths), n_vectors)) + 1
    lengths = lengths[:k]
    lengths[-1] -= int(lengths.sum()) - n_vectors
    n_bad = max(len(_BAD_CONFIGS), k // 50)
    lengths = np.concatenate([lengths, rng.integers(1, 5, n_bad)])
    cfg = _configs(rng, len(lengths))
    bad_cfg = cfg[k:]
    _break_configs(rng, bad_cfg)
    cfg[k:] = bad_cfg
    order = rng.permutation(len(lengths))
    lengths, cfg = lengths[order], cfg[order]
    valid = np.ones(len(lengths), bool)
    valid[np.argsort(order)[k:]] = False
    scene = _scenes(rng, cfg, valid)
    seqs = np.zeros(len(lengths), SEQ_DTYPE)
    seqs["cfg"] = cfg
    seqs["n_cycles"] = lengths
    seqs["seq_id"] = np.arange(len(lengths))
    geo = _geometry(rng, len(lengths))
    observer = (cfg["profile"] == PROFILE_SPEC) & (cfg["dist_tau_s"] > 0)
    cycles = _cycles(rng, lengths.astype(np.int64), geo, scene, cfg["d_keep_m"], observer)
    _holds(np.random.default_rng([seed, 330]), seqs["cfg"], valid)
    return VectorSet(seqs=seqs, cycles=cycles, seed=seed, scene=scene)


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
