"""OFFBOARD rules and MAVLink 2 signing against the SITL, with plain pymavlink clients.

Loss: GIVEN OFFBOARD with a 50 Hz setpoint stream, WHEN the stream stops, THEN the SITL leaves
OFFBOARD for AUTO.LOITER (hold) COM_OF_LOSS_T after the last setpoint (to the tick), and says so.
The SITL runs in lockstep with the test's client (simulated time advances only once the client
has answered the step, bambi_fw.sitl.pacing.LockstepPacer), so the windows hold in simulated
time however loaded the machine is.
Signing: GIVEN a key on the SITL, WHEN unsigned, wrongly signed and replayed
SET_POSITION_TARGET_LOCAL_NED, OBSTACLE_DISTANCE and COMMAND_LONG arrive, THEN none is acted
on and each is counted by reason; correctly signed frames are accepted.
"""

from __future__ import annotations

import math
import os
import socket
import time
from typing import Any, Iterator

import numpy as np
import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.avoidance import ObstacleDistance  # noqa: E402
from bambi_fw.gcs.station import connect  # noqa: E402
from bambi_fw.mavlink import px4_modes as pm  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402
from bambi_fw.mavlink.signing import key_from_passphrase, signing_timestamp_now  # noqa: E402
from bambi_fw.sitl import Sitl, SitlConfig  # noqa: E402
from bambi_fw.sitl.pacing import answer_steps  # noqa: E402

M = dialect()
TICK_S = SitlConfig().tick_s
KEY = key_from_passphrase("bambi test key")


def wait_msg(c: Any, pred: Any, timeout_s: float) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        m = c.recv_match(blocking=True, timeout=0.05)
        if m is not None and pred(m):
            return m
    return None


@pytest.fixture
def sitl() -> Iterator[Sitl]:
    s = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=8.0, world="empty", max_wall_s=90, lockstep=True))
    s.start()
    yield s
    s.stop()


def _airborne(c: Any) -> None:
    c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    assert wait_msg(c, lambda m: m.get_type() == "HEARTBEAT", 5)
    c.mav.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert wait_msg(c, lambda m: m.get_type() == "COMMAND_ACK" and m.result == 0, 5)
    c.mav.command_long_send(1, 1, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
    assert wait_msg(c, lambda m: m.get_type() == "STATUSTEXT" and "Takeoff complete" in m.text, 20)


def lockstep_client(url: str) -> Any:
    c = connect(url)
    answer_steps(c)
    return c


def test_offboard_needs_stream_and_loss_holds(sitl: Sitl) -> None:
    c = lockstep_client(sitl.url)
    try:
        _airborne(c)
        # no stream yet: OFFBOARD refused
        c.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, *pm.set_mode_params(pm.OFFBOARD), 0, 0, 0, 0)
        ack = wait_msg(c, lambda m: m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_DO_SET_MODE, 5)
        assert ack is not None and ack.result == M.MAV_RESULT_TEMPORARILY_REJECTED
        t_fcu = [0.0]

        def stream_until(pred: Any, timeout_s: float) -> Any:
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:
                m = c.recv_match(blocking=True, timeout=0.05)
                if m is None:
                    continue
                if m.get_type() == "LOCAL_POSITION_NED":
                    t_fcu[0] = m.time_boot_ms / 1000.0
                    c.mav.set_position_target_local_ned_send(m.time_boot_ms, 1, 1, M.MAV_FRAME_LOCAL_NED, 2552,
                                                             0, 0, -3.0, 0, 0, 0, 0, 0, 0, 0, 0)
                if pred(m):
                    return m
            return None

        stream_until(lambda m: False, 0.5)
        c.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, *pm.set_mode_params(pm.OFFBOARD), 0, 0, 0, 0)
        hb = stream_until(lambda m: m.get_type() == "HEARTBEAT" and m.custom_mode == pm.OFFBOARD.custom_mode, 5)
        assert hb is not None, "OFFBOARD not entered with a setpoint stream"
        assert stream_until(lambda m: m.get_type() == "LOCAL_POSITION_NED" and abs(m.z + 3.0) < 0.2, 15)
        t_stop = t_fcu[0]
        st = wait_msg(c, lambda m: m.get_type() == "STATUSTEXT" and "offboard signal lost" in m.text, 10)
        assert st is not None
        hb = wait_msg(c, lambda m: m.get_type() == "HEARTBEAT", 5)
        assert pm.Px4Mode.from_custom_mode(hb.custom_mode) == pm.LOITER
        # the failsafe fired COM_OF_LOSS_T (1 s) after the last setpoint, to the tick: the last
        # setpoint answered the LOCAL_POSITION_NED of t_stop and was applied before the next tick
        assert sitl.stats.offboard_failsafes == 1
        loss_t = next(t for t, _, txt in sitl._statustexts if "offboard signal lost" in txt)
        assert 1.0 <= loss_t - t_stop <= 1.0 + TICK_S + 1e-9
        assert sitl.stats.lockstep_dropped == 0 and sitl.stats.lockstep_steps > 0
    finally:
        c.close()


def test_body_offset_frames_rejected(sitl: Sitl) -> None:
    c = lockstep_client(sitl.url)
    try:
        c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        wait_msg(c, lambda m: m.get_type() == "HEARTBEAT", 5)
        for frame in (M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED):
            c.mav.set_position_target_local_ned_send(0, 1, 1, frame, 2552, 1, 1, -3, 0, 0, 0, 0, 0, 0, 0, 0)
        c.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0xFFF, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)
        wait_msg(c, lambda m: False, 0.5)
        assert sitl.stats.setpoints_rejected == 3
        assert sitl.stats.setpoints_accepted == 0
    finally:
        c.close()


def _frames(key: bytes | None, link_id: int = 0) -> list[bytes]:
    mav = M.MAVLink(None, srcSystem=1, srcComponent=240)
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.link_id = link_id
        mav.signing.sign_outgoing = True
        mav.signing.timestamp = signing_timestamp_now()
    od = ObstacleDistance(distances_cm=np.full(72, 300, dtype=np.uint16), increment_f_deg=5.0,
                          min_distance_cm=20, max_distance_cm=600, frame=12)
    msgs = [M.MAVLink_set_position_target_local_ned_message(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 2552, 0, 0, -3, 0, 0, 0,
                                                            0, 0, 0, 0, 0),
            od.to_mavlink(),
            M.MAVLink_command_long_message(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)]
    out = []
    for m in msgs:
        out.append(bytes(m.pack(mav)))
        mav.seq = (mav.seq + 1) % 256
    return out


def test_signing_rejects_unsigned_forged_and_replayed() -> None:
    s = Sitl(SitlConfig(connect="udpin:127.0.0.1:0", speed=4.0, world="empty", max_wall_s=60, signing_key=KEY))
    s.start()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    try:
        dst = ("127.0.0.1", s.port)
        good = _frames(KEY, link_id=3)
        for f in _frames(None) + _frames(key_from_passphrase("wrong key")):
            sock.sendto(f, dst)
        for f in good:
            sock.sendto(f, dst)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and s.signing.stats.accepted_signed < 3:
            time.sleep(0.02)
        armed_after_good = s.armed
        for f in good:  # replay the captured, correctly signed frames
            sock.sendto(f, dst)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and s.signing.stats.replayed < 3:
            time.sleep(0.02)
        st = s.signing.stats
        assert st.unsigned == 3 and st.bad_signature == 3 and st.replayed == 3
        for name in ("SET_POSITION_TARGET_LOCAL_NED", "OBSTACLE_DISTANCE", "COMMAND_LONG"):
            assert st.by_message[name] == 3
        assert st.accepted_signed == 3
        assert armed_after_good  # the one good COMMAND_LONG armed the vehicle
        assert s.stats.setpoints_accepted == 1 and s.stats.obstacle_in_accepted == 1
        assert s.stats.commands == {"MAV_CMD_COMPONENT_ARM_DISARM": 1}
    finally:
        sock.close()
        s.stop()


def test_proxy_faults_and_offboard_blackout(sitl: Sitl) -> None:
    """GIVEN a proxy with 20 % drop, duplicates and reordering both ways, WHEN a client flies
    OFFBOARD through it, THEN the 50 Hz stream survives the faults; WHEN the setpoints are
    blacked out, THEN the SITL holds within COM_OF_LOSS_T."""
    from bambi_fw.mavlink.proxy import Faults, LinkProxy

    f = dict(drop=0.2, duplicate=0.1, reorder=0.1, reorder_delay_s=0.02)
    proxy = LinkProxy(("127.0.0.1", sitl.port), up=Faults(**f), down=Faults(**f), seed=1)
    proxy.start()
    # the client answers the steps through the proxy too: a lost request or answer is
    # repeated by the SITL (every 20 ms wall), simulated time waits meanwhile
    c = lockstep_client(f"udpout:127.0.0.1:{proxy.port}")
    try:
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and not wait_msg(c, lambda m: m.get_type() == "HEARTBEAT", 0.3):
            c.mav.heartbeat_send(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        for cmd, params in ((M.MAV_CMD_COMPONENT_ARM_DISARM, (1, 0, 0, 0, 0, 0, 0)),
                            (M.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, math.nan, math.nan, math.nan, math.nan))):
            ok = None
            for _ in range(10):  # bounded retries through the lossy link
                c.mav.command_long_send(1, 1, cmd, 0, *params)
                ok = wait_msg(c, lambda m, cmd=cmd: m.get_type() == "COMMAND_ACK" and m.command == cmd, 0.5)
                if ok:
                    break
            assert ok is not None and ok.result == 0
        assert wait_msg(c, lambda m: m.get_type() == "EXTENDED_SYS_STATE" and m.landed_state == 2, 20)
        entered = False
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not entered:
            m = c.recv_match(blocking=True, timeout=0.05)
            if m is None:
                continue
            if m.get_type() == "LOCAL_POSITION_NED":
                c.mav.set_position_target_local_ned_send(m.time_boot_ms, 1, 1, M.MAV_FRAME_LOCAL_NED, 2552,
                                                         0, 0, -3.0, 0, 0, 0, 0, 0, 0, 0, 0)
                if m.time_boot_ms % 500 < 25:
                    c.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, *pm.set_mode_params(pm.OFFBOARD), 0, 0, 0, 0)
            entered = sitl.mode == pm.OFFBOARD
        assert entered
        t_end, wall_end = sitl.t_s + 8.0, time.monotonic() + 60  # 8 s simulated of lossy streaming
        while sitl.t_s < t_end and time.monotonic() < wall_end:
            m = c.recv_match(blocking=True, timeout=0.05)
            if m is not None and m.get_type() == "LOCAL_POSITION_NED":
                c.mav.set_position_target_local_ned_send(m.time_boot_ms, 1, 1, M.MAV_FRAME_LOCAL_NED, 2552,
                                                         0, 0, -3.0, 0, 0, 0, 0, 0, 0, 0, 0)
        assert sitl.mode == pm.OFFBOARD and sitl.stats.offboard_failsafes == 0
        assert proxy.stats.dropped > 0 and proxy.stats.duplicated > 0 and proxy.stats.reordered > 0
        proxy.faults["up"] = Faults(blackout=True, msgids=frozenset({84}))  # SET_POSITION_TARGET_LOCAL_NED
        t0 = sitl.t_s
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and sitl.stats.offboard_failsafes == 0:
            m = c.recv_match(blocking=True, timeout=0.05)
            if m is not None and m.get_type() == "LOCAL_POSITION_NED":
                c.mav.set_position_target_local_ned_send(m.time_boot_ms, 1, 1, M.MAV_FRAME_LOCAL_NED, 2552,
                                                         0, 0, -3.0, 0, 0, 0, 0, 0, 0, 0, 0)
        assert sitl.stats.offboard_failsafes == 1 and sitl.mode == pm.LOITER
        loss_t = next(t for t, _, txt in sitl._statustexts if "offboard signal lost" in txt)
        assert loss_t - t0 <= 1.0 + 0.2
    finally:
        c.close()
        proxy.stop()
