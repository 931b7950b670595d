"""A plain pymavlink client for the scenarios (the project's dialect, MAVLink 2), with waits in
simulated time where the autopilot's clock is on the wire."""

from __future__ import annotations

import math
import os
import struct
import time
from typing import Any, Callable, Iterable

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.gcs.station import connect  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

from .backends import Backend  # noqa: E402

M = dialect()
#: streams whose samples go stale: never kept for a later wait
PERIODIC = frozenset({"HEARTBEAT", "ATTITUDE", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT",
                      "GPS_RAW_INT", "SYS_STATUS", "EXTENDED_SYS_STATE", "SYSTEM_TIME", "VFR_HUD", "ALTITUDE",
                      "BATTERY_STATUS", "ESTIMATOR_STATUS", "POSITION_TARGET_LOCAL_NED", "MISSION_CURRENT",
                      "OBSTACLE_DISTANCE", "COLLISION_AVOIDANCE_STATUS"})


class Client:
    """One ground-station-like client (system 255, component 190)."""

    def __init__(self, backend: Backend) -> None:
        self.b = backend
        self.c = connect(backend.client_url)
        self.texts: list[Any] = []
        self.pending: list[Any] = []  #: messages that arrived while a command waited for its ACK
        self.t_boot_s = -math.inf  #: the autopilot's clock, s: the latest time_boot_ms it sent
        self._hb_sent = 0.0

    def close(self) -> None:
        self.c.close()

    @property
    def mav(self) -> Any:
        return self.c.mav

    def recv(self, timeout_s: float = 0.05) -> Any:
        now = time.monotonic()
        if now - self._hb_sent > 1.0:  # a ground station heartbeats at 1 Hz (PX4 tracks it)
            self._hb_sent = now
            self.keep_alive()
        m = self.c.recv_match(blocking=True, timeout=timeout_s)
        if m is not None and m.get_type() != "BAD_DATA":
            if m.get_type() == "STATUSTEXT":
                self.texts.append(m)
            tb = getattr(m, "time_boot_ms", None)
            if tb is not None and m.get_srcComponent() == 1:
                self.t_boot_s = max(self.t_boot_s, tb / 1000.0)
            return m
        return None

    def wait(self, pred: Callable[[Any], bool], sim_s: float, keep: bool = False) -> Any:
        """The first message for which ``pred`` holds; None after ``sim_s`` with a margin
        (``Backend.wall``'s, turned into simulated time) of the autopilot's clock
        (time_boot_ms). On a loaded machine PX4's lockstep runs below its speed factor, so
        the clock it keeps is the measure; the wall-clock bound, three times that margin,
        is only there for a clock that stopped."""
        for i, m in enumerate(self.pending):
            if pred(m):
                del self.pending[i]
                return m
        running = self.window(sim_s)
        while running():
            m = self.recv()
            if m is not None:
                if pred(m):
                    return m
                if keep and m.get_type() not in PERIODIC:  # a periodic stream's old sample is stale
                    self.pending.append(m)
                    del self.pending[:-2000]
        return None

    def window(self, sim_s: float) -> Callable[[], bool]:
        """A predicate that holds until ``sim_s`` with ``Backend.wall``'s margin has passed on
        the autopilot's clock (time_boot_ms, counted from the first one seen), or three times
        that margin in wall time (a clock that stopped)."""
        budget_sim_s = self.b.wall(sim_s) * self.b.speed
        deadline = time.monotonic() + 3.0 * self.b.wall(sim_s)
        t0 = [self.t_boot_s]

        def running() -> bool:
            if not math.isfinite(t0[0]):
                t0[0] = self.t_boot_s
            return time.monotonic() < deadline and not (math.isfinite(t0[0])
                                                        and self.t_boot_s - t0[0] >= budget_sim_s)
        return running

    def collect(self, sim_s: float, types: Iterable[str] | None = None) -> list[Any]:
        want = set(types) if types else None
        out = [m for m in self.pending if want is None or m.get_type() in want]
        self.pending = []
        deadline = time.monotonic() + sim_s / self.b.speed
        while time.monotonic() < deadline:
            m = self.recv()
            if m is not None and (want is None or m.get_type() in want):
                out.append(m)
        return out

    def connect(self) -> Any:
        """Heartbeats until the autopilot's HEARTBEAT arrives (PX4 learns our address from them),
        then, where the backend asks for it (``settle_boot_s``), until the autopilot's clock has
        run that long and its SYS_STATUS says it could arm (PX4's estimator has settled)."""
        deadline = time.monotonic() + 30
        hb = None
        while time.monotonic() < deadline and hb is None:
            self.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            hb = self.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1, 1.0)
        if hb is None:
            raise AssertionError("no HEARTBEAT from the autopilot")
        settle = float(self.b.extra.get("settle_boot_s", 0.0))
        deadline = time.monotonic() + 120
        while settle > 0 and time.monotonic() < deadline:
            m = self.wait(lambda m: m.get_type() == "SYS_STATUS", 2.0)
            t = self.wait(lambda m: m.get_type() == "ATTITUDE", 2.0)  # time_boot_ms: the autopilot clock
            if (m is not None and t is not None and m.onboard_control_sensors_health & M.MAV_SYS_STATUS_PREARM_CHECK
                    and t.time_boot_ms >= settle * 1000):
                break
        return hb

    def command(self, cmd: int, *params: float, comp: int = 1, sim_s: float = 3.0, tries: int = 3) -> Any:
        """COMMAND_LONG and its COMMAND_ACK (None if none came)."""
        p = list(params) + [0.0] * (7 - len(params))
        for _ in range(tries):
            self.mav.command_long_send(1, comp, cmd, 0, *p)
            ack = self.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == cmd, sim_s, keep=True)
            if ack is not None:
                return ack
        return None

    def param_read(self, name: str) -> Any:
        for _ in range(3):
            self.mav.param_request_read_send(1, 1, name.encode(), -1)
            m = self.wait(lambda m: m.get_type() == "PARAM_VALUE" and _pid(m) == name, 2.0)
            if m is not None:
                return m
        return None

    def param_set(self, name: str, value: float, ptype: int = M.MAV_PARAM_TYPE_REAL32) -> Any:
        """PARAM_SET; the PARAM_VALUE or PARAM_ERROR that answers it."""
        wire = value
        if ptype == M.MAV_PARAM_TYPE_INT32:
            wire = struct.unpack("<f", struct.pack("<i", int(value)))[0]
        self.mav.param_set_send(1, 1, name.encode(), wire, ptype)
        return self.wait(lambda m: (m.get_type() == "PARAM_VALUE" and _pid(m) == name)
                         or m.get_type() == "PARAM_ERROR", 3.0)

    def upload(self, items: list[tuple[Any, ...]], mission_type: int = 0) -> Any:
        """MISSION_COUNT, answer each MISSION_REQUEST(_INT) with the item; the final MISSION_ACK.

        Each item: (frame, command, p1, p2, p3, p4, x, y, z) with x, y as MISSION_ITEM_INT integers."""
        self.mav.mission_count_send(1, 1, len(items), mission_type)
        deadline = time.monotonic() + self.b.wall(10.0)
        t_count, requested = time.monotonic(), False
        while time.monotonic() < deadline:
            m = self.recv()
            if not requested and time.monotonic() - t_count > 1.5:  # MISSION_COUNT lost: send it again
                self.mav.mission_count_send(1, 1, len(items), mission_type)
                t_count = time.monotonic()
            if m is None:
                continue
            requested = requested or m.get_type() in ("MISSION_REQUEST_INT", "MISSION_REQUEST")
            t = m.get_type()
            if t in ("MISSION_REQUEST_INT", "MISSION_REQUEST") and m.mission_type == mission_type:
                f, cmd, p1, p2, p3, p4, x, y, z = items[m.seq]
                self.mav.mission_item_int_send(1, 1, m.seq, f, cmd, int(m.seq == 0), 1, p1, p2, p3, p4,
                                               int(x), int(y), float(z), mission_type)
            elif t == "MISSION_ACK" and m.mission_type == mission_type:
                return m
        return None

    def heartbeat(self) -> Any:
        return self.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1, 3.0)

    def mode(self) -> int:
        hb = self.heartbeat()
        assert hb is not None
        return int(hb.custom_mode)

    def armed(self) -> bool:
        hb = self.heartbeat()
        return bool(hb is not None and hb.base_mode & 128)

    def keep_alive(self) -> None:
        self.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)


def _pid(m: Any) -> str:
    pid = m.param_id if isinstance(m.param_id, str) else m.param_id.decode()
    return pid.rstrip("\x00")


def reassemble(texts: list[Any]) -> tuple[list[str], list[str]]:
    """(complete texts, problems) from STATUSTEXT chunks (MAVLink 2 id / chunk_seq)."""
    done, problems = [], []
    groups: dict[int, list[Any]] = {}
    for t in texts:
        raw = t.text if isinstance(t.text, str) else t.text.decode(errors="replace")
        if t.id == 0:
            done.append(raw.rstrip("\x00"))
            continue
        groups.setdefault(t.id, []).append((t.chunk_seq, raw))
    for gid, chunks in groups.items():
        seqs = [s for s, _ in chunks]
        if seqs != list(range(len(seqs))):
            problems.append(f"id {gid}: chunk_seq {seqs} not 0..n")
            continue
        body = "".join(r for _, r in chunks)
        full = [len(r.rstrip("\x00")) == 50 for _, r in chunks]
        if not all(full[:-1]) or full[-1]:
            problems.append(f"id {gid}: chunks not 50 characters up to a shorter last one")
        done.append(body.rstrip("\x00"))
    return done, problems


def nan() -> float:
    return math.nan
