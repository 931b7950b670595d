"""LinkProxy on loopback UDP: a blocked message id never passes, whatever the other faults;
everything else passes (no random faults here, so each count is exact)."""

from __future__ import annotations

import os
import socket
import time

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from bambi_fw.mavlink.proxy import Faults, LinkProxy  # noqa: E402

M = dialect()


def test_a_blocked_message_id_never_reaches_the_autopilot() -> None:
    # GIVEN an autopilot socket behind a proxy that blocks SET_POSITION_TARGET_LOCAL_NED (84) upwards
    ap = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    ap.bind(("127.0.0.1", 0))
    ap.settimeout(0.2)
    proxy = LinkProxy(ap.getsockname(), up=Faults(blocked=frozenset({84})), seed=1)
    proxy.start()
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    mav = M.MAVLink(None, srcSystem=1, srcComponent=240)
    try:
        # WHEN the client sends 10 setpoints and 10 heartbeats, interleaved
        for _ in range(10):
            sp = M.MAVLink_set_position_target_local_ned_message(0, 1, 1, 1, 0, 0, 0, -10, 0, 0, 0, 0, 0, 0, 0, 0)
            client.sendto(bytes(sp.pack(mav)), ("127.0.0.1", proxy.port))
            hb = M.MAVLink_heartbeat_message(M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)
            client.sendto(bytes(hb.pack(mav)), ("127.0.0.1", proxy.port))
        got: list[str] = []
        parser = M.MAVLink(None)
        end = time.monotonic() + 3.0
        while time.monotonic() < end and len(got) < 10:
            try:
                data, _ = ap.recvfrom(65535)
            except socket.timeout:
                continue
            got += [m.get_type() for m in parser.parse_buffer(data) or []]
        time.sleep(0.2)  # anything late would be in by now
        try:
            while True:
                data, _ = ap.recvfrom(65535)
                got += [m.get_type() for m in parser.parse_buffer(data) or []]
        except socket.timeout:
            pass
        # THEN the autopilot gets the 10 heartbeats and none of the setpoints
        assert got == ["HEARTBEAT"] * 10
        assert proxy.stats.dropped == 10
    finally:
        proxy.stop()
        client.close()
        ap.close()
