"""How simulated time is paced against the wall clock.

:class:`RealTimePacer`: tick k is due at ``wall_anchor + (t - t_anchor) / speed``. When the
loop falls behind by more than ``max_catchup_sim_s`` (it was descheduled, or the machine is too
slow) the anchor moves instead of running the backlog in a burst: a burst would compress
simulated time, and so COM_OF_LOSS_T, far below its wall-clock share.

A pacer only decides *when* the next tick may run; between ticks the loop keeps serving the
link (``serve``), so another pacer (a lockstep one that waits for a client's step) can be
swapped in without touching the vehicle.
"""

from __future__ import annotations

import time
from typing import Any, Callable, Protocol


class Pacer(Protocol):
    def wait_for_tick(self, t_s: float, tick_s: float, serve: Callable[[float], None]) -> None:
        """Return when the tick from ``t_s`` to ``t_s + tick_s`` may run; call ``serve(max_wait_s)``
        meanwhile (it waits at most ``max_wait_s`` for a datagram, then handles what is waiting)."""

    def wall_s(self) -> float:
        """Wall time since the pacer started, s."""


class RealTimePacer:
    """``speed`` simulated seconds per wall second, slipping rather than bursting."""

    def __init__(self, speed: float, t0_s: float, max_catchup_sim_s: float = 0.1) -> None:
        self.speed = speed
        self.max_catchup_sim_s = max_catchup_sim_s
        self._wall0 = time.perf_counter()
        self._wall_anchor = 0.0
        self._t_anchor = t0_s
        self.slips = 0
        self.slipped_wall_s = 0.0

    def wall_s(self) -> float:
        return time.perf_counter() - self._wall0

    def wait_for_tick(self, t_s: float, tick_s: float, serve: Callable[[float], None]) -> None:
        wall = self.wall_s()
        due = self._wall_anchor + (t_s - self._t_anchor + tick_s) / self.speed
        late = wall - due
        if late > self.max_catchup_sim_s / self.speed:
            self.slips += 1
            self.slipped_wall_s += late
            self._wall_anchor, self._t_anchor = wall, t_s
            due = self._wall_anchor + tick_s / self.speed
        serve(0.0)
        while (left := due - self.wall_s()) > 0:  # serve the link until this tick is due
            serve(min(left, 0.05))


class LockstepPacer:
    """Simulated time advances one tick only when every lockstep client has answered the step.

    The step handshake is MAVLink's TIMESYNC: before each tick the endpoint sends a request
    (``tc1 = 0``, ``ts1`` = simulated time since boot, ns) to every peer; a lockstep client
    answers (``tc1`` its own clock, non-zero; ``ts1`` echoed) once it has handled everything
    it received up to that request and has sent what it wants applied before the next tick.
    So a client's reaction to the telemetry of step k always lands before step k + 1, however
    slow the machine, and a timing measured in simulated time is exact (as PX4's lockstep
    SITL waits for its simulator).

    Clients: a peer becomes a lockstep client with its first answer; the clock holds at boot
    until ``min_clients`` have answered. A client that has not answered for ``timeout_s`` of
    wall time is dropped (it died or stopped answering) so the others are not held forever; it
    rejoins with its next answer. With no client left, ticks run at ``speed`` (real-time pace).
    ``speed`` also caps the pace while clients answer (None: as fast as they answer).
    """

    def __init__(self, send_request: Callable[[int], None], speed: float | None, min_clients: int = 1,
                 timeout_s: float = 2.0, resend_s: float = 0.02,
                 stopping: Callable[[], bool] = lambda: False) -> None:
        if min_clients < 0:
            raise ValueError(f"min_clients: must be >= 0, got {min_clients}")
        if not timeout_s > 0:
            raise ValueError(f"timeout_s: must be > 0 wall s, got {timeout_s}")
        self.send_request = send_request
        self.speed = speed
        self.min_clients = min_clients
        self.timeout_s = timeout_s
        self.resend_s = resend_s
        self.stopping = stopping  #: True when the loop is being stopped: stop waiting
        self._wall0 = time.perf_counter()
        self._answered: dict[object, int] = {}   #: client -> last ts1 it echoed
        self._last_wall: dict[object, float] = {}  #: client -> wall time of its last answer
        self._pending_ns: int | None = None
        self._started = False
        self._pace_wall = 0.0
        self.steps = 0
        self.dropped = 0       #: clients dropped for not answering within timeout_s
        self.free_ticks = 0    #: ticks run with no lockstep client left

    @property
    def clients(self) -> list[object]:
        return list(self._answered)

    def wall_s(self) -> float:
        return time.perf_counter() - self._wall0

    def on_answer(self, client: object, tc1: int, ts1: int) -> None:
        """A TIMESYNC from ``client``; requests (tc1 == 0) are not answers."""
        if tc1 == 0:
            return
        self._answered[client] = max(int(ts1), self._answered.get(client, -1))  # a late duplicate
        self._last_wall[client] = self.wall_s()

    def _all_answered(self, ns: int) -> bool:
        return all(v == ns for v in self._answered.values())

    def _drop_silent(self) -> None:
        now = self.wall_s()
        for c in [c for c, w in self._last_wall.items() if now - w > self.timeout_s]:
            if self._answered.get(c) != self._pending_ns:
                del self._answered[c], self._last_wall[c]
                self.dropped += 1

    def wait_for_tick(self, t_s: float, tick_s: float, serve: Callable[[float], None]) -> None:
        ns = int(round(t_s * 1e9))
        self._pending_ns = ns
        self.send_request(ns)
        sent = self.wall_s()
        while True:
            serve(0.0)
            if not self._started:
                ready = len(self._answered) >= self.min_clients and self._all_answered(ns)
            else:
                self._drop_silent()
                ready = self._all_answered(ns)
            if ready or self.stopping():
                break
            serve(0.01)
            if self.wall_s() - sent > self.resend_s:  # a client that connected meanwhile
                self.send_request(ns)
                sent = self.wall_s()
        if not self._answered and self._started:
            self.free_ticks += 1
        self._started = True
        self.steps += 1
        # the pace cap: never faster than speed (no catch-up bursts: a late tick just runs)
        if self.speed is not None or not self._answered:
            speed = self.speed if self.speed is not None else 1.0
            self._pace_wall = max(self._pace_wall + tick_s / speed, self.wall_s() - tick_s / speed)
            while (left := self._pace_wall - self.wall_s()) > 0:
                serve(min(left, 0.05))


def answer_steps(conn: Any, autopilot: tuple[int, int] = (1, 1)) -> None:
    """Make a pymavlink connection a lockstep client of :class:`LockstepPacer`: each step
    request of ``autopilot`` (TIMESYNC, tc1 = 0) is answered when the parser reaches it.

    The requests come after the step's telemetry on the same socket, so a caller that reacts to
    each message as it reads it (a setpoint per LOCAL_POSITION_NED) has sent its reaction before
    the answer; while it reads nothing, simulated time stands still.
    """
    mav = conn.mav

    def on_message(msg: Any) -> None:
        if msg.get_type() == "TIMESYNC" and msg.tc1 == 0 and \
                (msg.get_srcSystem(), msg.get_srcComponent()) == autopilot:
            mav.timesync_send(max(1, time.monotonic_ns()), int(msg.ts1))

    mav.set_callback(on_message)
