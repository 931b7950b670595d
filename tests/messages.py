"""Random OBSTACLE_DISTANCE batches for the differential and property tests."""

from __future__ import annotations

import numpy as np

from bambi_fw.avoidance import OBSTACLE_MSG_DTYPE, UNUSED


def random_messages(rng: np.random.Generator, n: int, *, invalid_share: float = 0.03) -> np.ndarray:
    """n messages mixing every convention: frames 0/1/12, signed increment_f, offsets,
    sparse arrays, max+1 'no obstacle' readings, touching (0) readings, and a few
    invalid messages (bad frame, zero increment, min > max)."""
    m = np.zeros(n, dtype=OBSTACLE_MSG_DTYPE)
    dmax = rng.integers(100, 4000, n)
    dmin = (rng.random(n) * 0.3 * dmax).astype(np.int64) * (rng.random(n) < 0.8)
    d = rng.integers(0, 1, (n, 72)) + (rng.random((n, 72)) * 1.2 * dmax[:, None]).astype(np.int64)
    d = np.minimum(d, UNUSED)
    # some readings are "no obstacle" (max + 1), some unused, some touching
    r = rng.random((n, 72))
    d = np.where(r < 0.25, dmax[:, None] + 1, d)
    d = np.where((r > 0.25) & (r < 0.30), UNUSED, d)
    d = np.where((r > 0.30) & (r < 0.31), 0, d)
    # sparse tails: the sensor uses only the first k elements
    k = rng.integers(8, 73, n)
    d = np.where(np.arange(72)[None, :] >= k[:, None], UNUSED, d)
    m["distances_cm"] = d
    m["min_distance_cm"] = dmin
    m["max_distance_cm"] = dmax
    m["increment_deg"] = rng.integers(1, 11, n)
    use_f = rng.random(n) < 0.6
    inc_f = rng.uniform(0.5, 10.0, n) * np.where(rng.random(n) < 0.5, -1.0, 1.0)
    m["increment_f_deg"] = np.where(use_f, inc_f, 0.0)
    m["angle_offset_deg"] = np.where(rng.random(n) < 0.7, rng.uniform(-360, 360, n), 0.0)
    m["frame"] = rng.choice(np.array([0, 1, 12], dtype=np.uint8), n)
    m["time_usec"] = rng.integers(0, 1 << 40, n)
    bad = rng.random(n) < invalid_share
    kind = rng.integers(0, 3, n)
    m["frame"] = np.where(bad & (kind == 0), 7, m["frame"])
    m["increment_deg"] = np.where(bad & (kind == 1), 0, m["increment_deg"])
    m["increment_f_deg"] = np.where(bad & (kind == 1), 0.0, m["increment_f_deg"])
    m["min_distance_cm"] = np.where(bad & (kind == 2), m["max_distance_cm"] + 1, m["min_distance_cm"])
    return m


def random_cycle_inputs(rng: np.random.Generator, n: int, *, rate_hz: float = 20.0,
                        gap_share: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """yaw (rad), receive times (us) with occasional gaps past the timeout, thrust setpoints
    (NED, normalised) and velocities (m/s, NED) for n cycles."""
    yaw = rng.uniform(-np.pi, np.pi, n).astype(np.float32)
    dt = np.full(n, 1e6 / rate_hz)
    dt = np.where(rng.random(n) < gap_share, rng.uniform(3e5, 1.2e6, n), dt)
    t = (1_000_000 + np.cumsum(dt)).astype(np.uint64)
    sp = np.column_stack([
        rng.normal(0, 0.15, n), rng.normal(0, 0.15, n), -rng.uniform(0.2, 0.9, n)
    ]).astype(np.float32)
    vel = rng.normal(0, 3.0, (n, 3)).astype(np.float32)
    return yaw, t, sp, vel


def steady_runs(rng: np.random.Generator, msgs: np.ndarray, yaw: np.ndarray, *,
                mean_run: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """The same batch with the scan geometry (frame, increments, offset) held over runs of
    messages (geometric lengths, mean ``mean_run``) and the yaw walking slowly within a run
    (0.5 deg per message, so that body-frame runs sometimes turn past the hold's limit):
    a sensor that keeps its layout, as the hold needs to be exercised. Invalid messages
    stay invalid."""
    n = len(msgs)
    out = msgs.copy()
    start = np.flatnonzero(np.r_[True, rng.random(n - 1) < 1.0 / mean_run])
    run_of = np.repeat(np.arange(len(start)), np.diff(np.r_[start, n]))
    first = start[run_of]
    bad = (msgs["frame"] == 7) | ((msgs["increment_deg"] == 0) & (msgs["increment_f_deg"] == 0))
    for f in ("frame", "increment_deg", "increment_f_deg", "angle_offset_deg"):
        out[f] = np.where(bad, msgs[f], msgs[f][first])
    step = rng.normal(0.0, np.radians(0.5), n)
    walk = np.cumsum(step)
    yaw_out = (yaw[first] + walk - walk[first]).astype(np.float32)
    return out, yaw_out
