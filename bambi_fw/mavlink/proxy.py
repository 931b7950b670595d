"""A UDP link proxy between MAVLink clients and an autopilot that drops, delays, duplicates and
reorders datagrams (one MAVLink frame each, as pymavlink and our endpoint send them).

Clients connect to the proxy's port (OS-assigned by default); it forwards to ``upstream``.
Faults are per direction (``up`` = client -> autopilot, ``down`` = autopilot -> client), can
be limited to message ids, and can be changed while running (``blackout``). Randomness comes
from one seeded generator. Time is wall time.
"""

from __future__ import annotations

import heapq
import random
import select
import socket
import threading
import time
from dataclasses import dataclass, field


@dataclass
class Faults:
    """Faults of one direction. Probabilities in [0, 1]; delays s (wall)."""

    drop: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0           #: probability that a datagram is held back by reorder_delay_s
    delay_s: float = 0.0
    reorder_delay_s: float = 0.05
    msgids: frozenset[int] | None = None  #: apply only to these message ids (None = all)
    blackout: bool = False         #: drop everything matching msgids
    #: message ids always dropped, while the rest of the traffic sees the faults above (a
    #: stream that never arrives on an otherwise lossy link)
    blocked: frozenset[int] = frozenset()

    def __post_init__(self) -> None:
        for n in ("drop", "duplicate", "reorder"):
            v = getattr(self, n)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"Faults.{n}: must be in [0, 1], got {v}")
        if self.delay_s < 0 or self.reorder_delay_s < 0:
            raise ValueError("Faults: delays must be >= 0 s")


@dataclass
class ProxyStats:
    forwarded: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0
    by_direction: dict[str, int] = field(default_factory=lambda: {"up": 0, "down": 0})


def _msgid(d: bytes) -> int:
    if len(d) >= 10 and d[0] == 0xFD:
        return d[7] | (d[8] << 8) | (d[9] << 16)
    if len(d) >= 6 and d[0] == 0xFE:
        return d[5]
    return -1


class LinkProxy:
    """Run with start()/stop(). ``port`` is where clients connect (udpout:127.0.0.1:port)."""

    def __init__(self, upstream: tuple[str, int], up: Faults | None = None, down: Faults | None = None,
                 listen: tuple[str, int] = ("127.0.0.1", 0), seed: int = 0) -> None:
        self.upstream = upstream
        self.faults = {"up": up or Faults(), "down": down or Faults()}
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.bind(listen)
        self.back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.back.bind((listen[0], 0))
        self.port = int(self.front.getsockname()[1])
        self.client: tuple[str, int] | None = None
        self.stats = ProxyStats()
        self._rng = random.Random(seed)
        self._queue: list[tuple[float, int, str, bytes]] = []
        self._n = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="bambi-proxy", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        self.front.close()
        self.back.close()

    def _enqueue(self, direction: str, data: bytes) -> None:
        f = self.faults[direction]
        now = time.monotonic()
        if f.blocked and _msgid(data) in f.blocked:
            self.stats.dropped += 1
            return
        if f.msgids is None or _msgid(data) in f.msgids:
            if f.blackout or self._rng.random() < f.drop:
                self.stats.dropped += 1
                return
            delay = f.delay_s
            if self._rng.random() < f.reorder:
                delay += f.reorder_delay_s
                self.stats.reordered += 1
            copies = 2 if self._rng.random() < f.duplicate else 1
            self.stats.duplicated += copies - 1
        else:
            delay, copies = 0.0, 1
        for _ in range(copies):
            self._n += 1
            heapq.heappush(self._queue, (now + delay, self._n, direction, data))

    def _flush(self) -> None:
        now = time.monotonic()
        while self._queue and self._queue[0][0] <= now:
            _, _, direction, data = heapq.heappop(self._queue)
            try:
                if direction == "up":
                    self.back.sendto(data, self.upstream)
                elif self.client is not None:
                    self.front.sendto(data, self.client)
            except OSError:
                continue
            self.stats.forwarded += 1
            self.stats.by_direction[direction] += 1

    def _run(self) -> None:
        while not self._stop.is_set():
            timeout = 0.01
            if self._queue:
                timeout = max(0.0, min(timeout, self._queue[0][0] - time.monotonic()))
            try:
                r, _, _ = select.select([self.front, self.back], [], [], timeout)
            except (OSError, ValueError):
                break
            for s in r:
                try:
                    data, addr = s.recvfrom(65535)
                except OSError:
                    continue
                if s is self.front:
                    self.client = addr
                    self._enqueue("up", data)
                else:
                    self._enqueue("down", data)
            self._flush()
