"""In-flight bit-exact check: replay PX4's logged avoidance cycles through the host build.

Every position-controller cycle the patched PX4 publishes ``vehicle_collision_avoidance_thrust``
with the exact inputs it fed the module (configuration words, the scan it ingested and the
ingest time, yaw, velocity, thrust setpoint, cycle time) and what the module returned. PX4's
logger writes every message to its ULog. Here each logged cycle is fed, in order, through one
module state of the host build (``bambi_fw._native``, the same C sources compiled by this
project's own flags) and every output is compared bit for bit: the three status codes, the
resulting thrust setpoint, the report's distances, repulsive thrust, bearing, valid count and
flags. Any difference is a mismatch; the first one is reported field by field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

TOPIC = "vehicle_collision_avoidance_thrust"
N_DIST = 72


@dataclass
class ReplayResult:
    """Outcome of the replay. cycles: logged cycles; replayed: cycles run through the host
    module (enabled ones); mismatches: cycles with at least one differing output."""

    ulog: str
    cycles: int = 0
    replayed: int = 0
    ingests: int = 0
    mismatches: int = 0
    cycle_gaps: int = 0
    first_mismatch: dict[str, Any] | None = None
    fields_compared: list[str] = field(default_factory=list)
    nonzero_thrust_cycles: int = 0
    modified_cycles: int = 0  #: cycles whose thrust setpoint the module changed (repulsion, braking, saturation)
    statuses: dict[str, dict[int, int]] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"ulog": self.ulog, "cycles": self.cycles, "replayed": self.replayed, "ingests": self.ingests,
                "mismatches": self.mismatches, "cycle_gaps": self.cycle_gaps, "first_mismatch": self.first_mismatch,
                "fields_compared": self.fields_compared, "nonzero_thrust_cycles": self.nonzero_thrust_cycles, "modified_cycles": self.modified_cycles,
                "statuses": {k: {str(s): n for s, n in v.items()} for k, v in self.statuses.items()}}


def load_cycles(ulog_path: Path) -> dict[str, np.ndarray]:
    """The logged messages as arrays (pyulog field names; arrays as 'name[i]')."""
    from pyulog import ULog

    ulog = ULog(str(ulog_path), [TOPIC])
    ds = [d for d in ulog.data_list if d.name == TOPIC]
    if not ds:
        raise ValueError(f"{ulog_path}: no {TOPIC} messages (not the patched PX4, or the module never ran)")
    return ds[0].data


def _bits(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float32).reshape(-1).view(np.uint32)


def replay(ulog_path: Path, data: dict[str, np.ndarray] | None = None) -> ReplayResult:
    """Replay every logged cycle of ``ulog_path`` (or of ``data``, as load_cycles returns it)."""
    from bambi_fw._native import ffi, lib

    d = data if data is not None else load_cycles(Path(ulog_path))
    n = len(d["cycle"])
    res = ReplayResult(ulog=str(ulog_path), cycles=n)
    res.fields_compared = ["status_ingest", "status_thrust", "status_apply", "thrust_sp[3]", "lowest_distance",
                           "lowest_distance_filtered", "avoidance_thrust[2]", "obstacle_bearing", "valid_count",
                           "flags"]
    order = np.argsort(d["cycle"], kind="stable")
    av = ffi.new("bf_avoidance_t *")
    cfg = ffi.new("bf_avoidance_config_t *")
    msg = ffi.new("bf_obstacle_msg_t *")
    vel = ffi.new("float[3]")
    sp_in = ffi.new("float[3]")
    sp_out = ffi.new("float[3]")
    thr = ffi.new("float[2]")
    rep = ffi.new("bf_avoidance_report_t *")
    nwords = ffi.sizeof("bf_avoidance_config_t") // 4
    prev_cycle = None
    words = np.stack([d[f"config_words[{k}]"] for k in range(nwords)], axis=1).astype(np.uint32)
    dist = np.stack([d[f"distances[{k}]"] for k in range(N_DIST)], axis=1).astype(np.uint16)
    for kk in ("status_ingest", "status_thrust", "status_apply"):
        res.statuses[kk] = {}
    synced = False  # True while the host state is known to equal PX4's
    for i in order:
        cyc = int(d["cycle"][i])
        if prev_cycle is not None and cyc != prev_cycle + 1:
            res.cycle_gaps += 1
            synced = False  # a lost message: the state is unknown until the next re-init
        elif prev_cycle is None and cyc == 0:
            synced = True  # cycle 0 is the constructor's init (reinit is set there too)
        prev_cycle = cyc
        if int(d["reinit"][i]):
            ffi.memmove(cfg, words[i].tobytes(), nwords * 4)
            st = lib.bf_avoidance_init(av, cfg)
            if st != 0:
                raise ValueError(f"cycle {cyc}: logged configuration rejected by the host build (status {st})")
            synced = True
        if not int(d["enabled"][i]) or not synced:
            continue
        got: dict[str, Any] = {}
        want: dict[str, Any] = {}
        st_in = 0
        if int(d["ingested"][i]):
            res.ingests += 1
            msg.time_usec = int(d["ingest_time_us"][i])
            ffi.memmove(msg.distances_cm, dist[i].tobytes(), N_DIST * 2)
            msg.min_distance_cm = int(d["min_distance"][i])
            msg.max_distance_cm = int(d["max_distance"][i])
            msg.increment_f_deg = float(np.float32(d["increment_f"][i]))
            msg.angle_offset_deg = float(np.float32(d["angle_offset"][i]))
            msg.increment_deg = int(d["increment_deg"][i])
            msg.sensor_type = int(d["sensor_type"][i])
            msg.frame = int(d["frame"][i])
            msg.reserved = 0
            st_in = int(lib.bf_avoidance_ingest(av, msg, float(np.float32(d["yaw"][i])), int(d["ingest_time_us"][i])))
        got["status_ingest"], want["status_ingest"] = st_in, int(d["status_ingest"][i])
        for k in range(3):
            vel[k] = float(np.float32(d[f"velocity[{k}]"][i]))
            sp_in[k] = float(np.float32(d[f"desired_thrust[{k}]"][i]))
        st_t = int(lib.bf_avoidance_thrust(av, int(d["now_us"][i]), vel if int(d["velocity_valid"][i]) else ffi.NULL,
                                           thr))
        st_a = int(lib.bf_avoidance_apply(av, sp_in, sp_out))
        lib.bf_avoidance_get_report(av, rep)
        got["status_thrust"], want["status_thrust"] = st_t, int(d["status_thrust"][i])
        got["status_apply"], want["status_apply"] = st_a, int(d["status_apply"][i])
        for kk, s in (("status_ingest", st_in), ("status_thrust", st_t), ("status_apply", st_a)):
            if kk != "status_ingest" or int(d["ingested"][i]):
                res.statuses[kk][s] = res.statuses[kk].get(s, 0) + 1
        if st_a >= 0:
            got["thrust_sp"] = _bits([sp_out[k] for k in range(3)])
        else:
            got["thrust_sp"] = _bits([sp_in[k] for k in range(3)])
        want["thrust_sp"] = _bits([d[f"thrust_sp[{k}]"][i] for k in range(3)])
        got["lowest_distance"], want["lowest_distance"] = _bits(rep.lowest_distance_m), _bits(d["lowest_distance"][i])
        got["lowest_distance_filtered"] = _bits(rep.lowest_distance_filtered_m)
        want["lowest_distance_filtered"] = _bits(d["lowest_distance_filtered"][i])
        got["avoidance_thrust"] = _bits([rep.avoidance_thrust_ne[0], rep.avoidance_thrust_ne[1]])
        want["avoidance_thrust"] = _bits([d["avoidance_thrust[0]"][i], d["avoidance_thrust[1]"][i]])
        got["obstacle_bearing"], want["obstacle_bearing"] = _bits(rep.obstacle_bearing_rad), _bits(d["obstacle_bearing"][i])
        got["valid_count"], want["valid_count"] = int(rep.valid_count), int(d["valid_count"][i])
        got["flags"], want["flags"] = int(rep.flags), int(d["flags"][i])
        res.replayed += 1
        if rep.avoidance_thrust_ne[0] != 0.0 or rep.avoidance_thrust_ne[1] != 0.0:
            res.nonzero_thrust_cycles += 1
        if st_a >= 0 and not np.array_equal(_bits([sp_out[k] for k in range(3)]), _bits([sp_in[k] for k in range(3)])):
            res.modified_cycles += 1
        diff = [k for k in got if not np.array_equal(np.asarray(got[k]), np.asarray(want[k]))]
        if diff:
            res.mismatches += 1
            if res.first_mismatch is None:
                res.first_mismatch = {"cycle": cyc, "fields": {
                    k: {"px4": np.asarray(want[k]).tolist(), "host": np.asarray(got[k]).tolist()} for k in diff}}
    return res
