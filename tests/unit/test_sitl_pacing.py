"""The lockstep pacer against scripted clients: when a tick may run is decided by the answers.

A fake clock stands in for the wall clock (``serve`` advances it), so every case is exact.
"""

from __future__ import annotations

import pytest

from bambi_fw.sitl import pacing
from bambi_fw.sitl.pacing import LockstepPacer


class Link:
    """The endpoint side: records step requests; ``script(now, requests)`` runs on each serve."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.now = 0.0
        self.requests: list[int] = []
        self.script = lambda link: None
        monkeypatch.setattr(pacing.time, "perf_counter", lambda: self.now)

    def send(self, ns: int) -> None:
        self.requests.append(ns)

    def serve(self, wait_s: float) -> None:
        self.now += max(wait_s, 1e-4)
        self.script(self)


def test_clock_holds_at_boot_until_the_client_answers(monkeypatch: pytest.MonkeyPatch) -> None:
    link = Link(monkeypatch)
    p = LockstepPacer(link.send, speed=None, min_clients=1, timeout_s=2.0)
    # GIVEN a client that answers only after 3 s of wall time
    link.script = lambda l: p.on_answer("a", 7, l.requests[-1]) if l.now > 3.0 else None
    # WHEN the first tick is asked for
    p.wait_for_tick(0.0, 0.02, link.serve)
    # THEN it ran only after the answer, the request was repeated meanwhile (a late joiner
    # sees one), and each request carried simulated time 0 ns
    assert link.now > 3.0
    assert len(link.requests) > 10 and set(link.requests) == {0}


def test_each_tick_waits_for_every_client_and_requests_carry_simulated_ns(monkeypatch: pytest.MonkeyPatch) -> None:
    link = Link(monkeypatch)
    p = LockstepPacer(link.send, speed=None, min_clients=2, timeout_s=5.0)
    answers: list[tuple[str, int, float]] = []

    def script(l: Link) -> None:
        ns = l.requests[-1]
        # "a" answers at once, "b" 0.5 s wall later: the tick waits for "b"
        if ("a", ns) not in [(c, n) for c, n, _ in answers]:
            p.on_answer("a", 1, ns)
            answers.append(("a", ns, l.now))
        if l.now - answers[-1][2] > 0.5 and ("b", ns) not in [(c, n) for c, n, _ in answers]:
            p.on_answer("b", 1, ns)
            answers.append(("b", ns, l.now))

    link.script = script
    t = 0.0
    starts = []
    for _ in range(3):
        p.wait_for_tick(t, 0.02, link.serve)
        starts.append(link.now)
        t = round(t + 0.02, 9)
    assert [n for c, n, _ in answers if c == "b"] == [0, 20_000_000, 40_000_000]
    # every tick began after b's answer to its own request, which came >= 0.5 s after a's
    b_times = [w for c, _, w in answers if c == "b"]
    assert all(s >= b for s, b in zip(starts, b_times))
    assert all(b2 - b1 >= 0.5 for b1, b2 in zip(b_times, b_times[1:]))
    assert p.steps == 3 and p.dropped == 0


def test_a_request_echo_or_stale_answer_does_not_release_the_tick(monkeypatch: pytest.MonkeyPatch) -> None:
    link = Link(monkeypatch)
    p = LockstepPacer(link.send, speed=None, min_clients=1, timeout_s=1.0)
    p.on_answer("a", 1, 0)
    p.wait_for_tick(0.0, 0.02, link.serve)  # a answered step 0 beforehand: runs at once
    t_ready = []

    def script(l: Link) -> None:
        p.on_answer("a", 0, 20_000_000)        # a request of its own (tc1 = 0), not an answer
        p.on_answer("a", 1, 0)                 # a late duplicate of the old answer
        if l.now > 0.3 and not t_ready:
            t_ready.append(l.now)
            p.on_answer("a", 1, 20_000_000)
    link.script = script
    p.wait_for_tick(0.02, 0.02, link.serve)
    assert t_ready and link.now >= t_ready[0] and p.dropped == 0


def test_a_silent_client_is_dropped_and_the_rest_run_on(monkeypatch: pytest.MonkeyPatch) -> None:
    link = Link(monkeypatch)
    p = LockstepPacer(link.send, speed=None, min_clients=2, timeout_s=2.0)
    p.on_answer("a", 1, 0)
    p.on_answer("dead", 1, 0)
    p.wait_for_tick(0.0, 0.02, link.serve)
    # "dead" never answers again; "a" answers every request at once
    link.script = lambda l: p.on_answer("a", 1, l.requests[-1])
    w0 = link.now
    p.wait_for_tick(0.02, 0.02, link.serve)
    # held for the timeout (2 s wall, not less), then released without "dead"
    assert 2.0 <= link.now - w0 < 2.2
    assert p.dropped == 1 and p.clients == ["a"]
    w1 = link.now
    p.wait_for_tick(0.04, 0.02, link.serve)
    assert link.now - w1 < 0.01


def test_speed_caps_the_pace(monkeypatch: pytest.MonkeyPatch) -> None:
    link = Link(monkeypatch)
    p = LockstepPacer(link.send, speed=4.0, min_clients=1, timeout_s=2.0)
    link.script = lambda l: p.on_answer("a", 1, l.requests[-1])
    t = 0.0
    for _ in range(100):
        p.wait_for_tick(t, 0.02, link.serve)
        t = round(t + 0.02, 9)
    # 100 ticks of 20 ms at 4x: 0.5 s of wall time at least, and not much more
    assert 0.49 <= link.now <= 0.55


@pytest.mark.parametrize(("kwargs", "name"), [({"min_clients": -1}, "min_clients"), ({"timeout_s": 0.0}, "timeout_s")])
def test_bad_settings_name_the_field(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        LockstepPacer(lambda ns: None, speed=None, **kwargs)  # type: ignore[arg-type]


def test_a_lockstep_sitl_nobody_answers_still_stops_at_max_wall_s() -> None:
    from bambi_fw.sitl import Sitl, SitlConfig

    # GIVEN a lockstep SITL waiting at boot for a client that never comes
    sitl = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", world="empty", lockstep=True, max_wall_s=0.3))
    stats = sitl.run()
    # THEN it gives up at max_wall_s having run no tick (the clock held at 0)
    assert stats.exit == "MAX_WALL" and stats.sim_s <= sitl.cfg.tick_s and stats.lockstep_steps <= 1
