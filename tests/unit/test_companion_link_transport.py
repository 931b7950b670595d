"""VehicleLink's transport: what it asks of pymavlink's connection, seen from the other end.

A serial or TCP link to the autopilot (a telemetry radio, mavlink-router's TCP server) that drops
must come back by itself: the companion must not lose its flight controller for good because
the peer restarted. A flood of messages must not hold the 50 Hz loop: one poll reads at most
MAX_POLL_BATCH. And the link speaks MAVLink 2 even in a process that never asked for it.
"""

from __future__ import annotations

import os
import socket
import time
from typing import Any, Callable

import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion.vehicle import MAX_POLL_BATCH, VehicleLink  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

M = dialect()


def _bytes_from_autopilot(msg: Any) -> bytes:
    return bytes(msg.pack(M.MAVLink(None, srcSystem=1, srcComponent=1)))


def _heartbeat(armed: bool) -> Any:
    base = pm.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (pm.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
    return M.MAVLink_heartbeat_message(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base, 0,
                                       M.MAV_STATE_ACTIVE, 3)


def _poll_until(lk: VehicleLink, done: Callable[[], bool], wall_s: float = 3.0) -> bool:
    end = time.monotonic() + wall_s
    while time.monotonic() < end:
        lk.poll(0.02)
        if done():
            return True
    return False


def test_a_tcp_link_that_the_autopilot_drops_connects_again() -> None:
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(2)
    server.settimeout(3.0)
    lk = VehicleLink(f"tcp:127.0.0.1:{server.getsockname()[1]}")
    try:
        first, _ = server.accept()
        first.sendall(_bytes_from_autopilot(_heartbeat(armed=True)))
        assert _poll_until(lk, lambda: lk.state.armed)
        first.close()                       # the peer goes away (restart, radio out of range)
        try:
            lk.poll(0.05)                   # the link reads the end of the stream
        except ConnectionError:
            # closed with our HEARTBEATs unread, the peer resets the stream: pymavlink dials
            # again and then re-raises, and run_companion takes it as a link fault
            pass
        second, _ = server.accept()         # and dials again: no accept, no link (socket.timeout)
        second.sendall(_bytes_from_autopilot(_heartbeat(armed=False)))
        assert _poll_until(lk, lambda: not lk.state.armed)
        second.close()
    finally:
        lk.close()
        server.close()


class _FloodConn:
    """Stands in for the pymavlink connection: every message already waiting."""

    def __init__(self, msgs: list[Any]) -> None:
        self.msgs = msgs

    def recv_match(self, blocking: bool, timeout: float) -> Any:
        return self.msgs.pop(0) if self.msgs else None


def test_one_poll_reads_at_most_max_poll_batch_and_the_next_the_rest(monkeypatch: pytest.MonkeyPatch) -> None:
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    lk = VehicleLink(f"udpout:127.0.0.1:{rx.getsockname()[1]}")
    try:
        parse = M.MAVLink(None)
        waiting = [parse.parse_buffer(_bytes_from_autopilot(
            M.MAVLink_attitude_message(10 * (i + 1), 0.0, 0.0, i * 1e-4, 0.0, 0.0, 0.0)))[0]
            for i in range(MAX_POLL_BATCH + 500)]
        monkeypatch.setattr(lk, "conn", _FloodConn(waiting))
        assert MAX_POLL_BATCH == 2000
        assert lk.poll(0.0) == MAX_POLL_BATCH
        # the last one read is the batch's last: its yaw and boot time
        assert lk.state.yaw_rad == pytest.approx((MAX_POLL_BATCH - 1) * 1e-4, abs=1e-7)
        assert lk.state.t_s == pytest.approx(MAX_POLL_BATCH * 10 / 1000.0)
        assert lk.poll(0.0) == 500
        assert lk.poll(0.0) == 0
        monkeypatch.undo()
    finally:
        lk.close()
        rx.close()


def test_the_link_sets_mavlink2_for_pymavlink_when_the_process_has_not(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MAVLINK20", raising=False)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(2.0)
    lk = VehicleLink(f"udpout:127.0.0.1:{rx.getsockname()[1]}")
    try:
        assert os.environ["MAVLINK20"] == "1"
        lk.poll(0.0)                        # the first poll sends our HEARTBEAT
        data = rx.recv(512)
        assert data[0] == 0xFD              # MAVLink 2's start byte
    finally:
        lk.close()
        rx.close()
