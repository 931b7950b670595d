"""Client scenarios, written once and run against every backend (``bambi`` and, when built,
``px4``). Each asserts PX4's observable behaviour as a client sees it (ACK results, modes,
message rates, parameter semantics); a scenario marked ``px4_difference`` asserts where this
SITL is stricter than PX4 (hardening), and is an expected failure on PX4.

Time: waits are in simulated seconds converted with the backend's speed (client.wait); rates
are measured on the autopilot's own clock (time_boot_ms / time_usec on the wire).
"""

from __future__ import annotations

import math
import struct
import time
from typing import Any, Iterator

import numpy as np
import pytest

from bambi_fw.geo import LocalTangentPlane
from bambi_fw.mavlink import px4_modes as pm

from .backends import Backend
from .client import M, Client, reassemble

NAN = math.nan
REL = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
MIS = M.MAV_FRAME_MISSION
USER_1 = 31010  # MAV_CMD_USER_1: no autopilot implements it


@pytest.fixture
def client(backend: Backend) -> Iterator[Client]:
    c = Client(backend)
    c.connect()
    yield c
    c.close()


def _ll(backend: Backend, north_m: float, east_m: float) -> tuple[int, int]:
    ltp = LocalTangentPlane(*backend.home)
    lat, lon, _ = ltp.from_ned(np.array([north_m, east_m, 0.0]))
    return int(round(float(lat[0]) * 1e7)), int(round(float(lon[0]) * 1e7))


class _Trace:
    """What the vehicle did while a wait ran (mode, armed, landed state, mission progress, in
    the autopilot's clock) and what it said: the message of an assertion about a flight."""

    def __init__(self, client: Client) -> None:
        self.c = client
        self.events: list[tuple[float, str]] = []
        self._last: dict[str, str] = {}

    def watching(self, pred: Any) -> Any:
        def f(m: Any) -> bool:
            t = m.get_type()
            if m.get_srcComponent() == 1:
                ev = {"HEARTBEAT": lambda: ("mode", f"{pm.Px4Mode.from_custom_mode(m.custom_mode).name}"
                                             f"{' armed' if m.base_mode & pm.MAV_MODE_FLAG_SAFETY_ARMED else ''}"),
                      "MISSION_CURRENT": lambda: ("current", str(m.seq)),
                      "MISSION_ITEM_REACHED": lambda: ("reached", str(m.seq)),
                      "EXTENDED_SYS_STATE": lambda: ("landed_state", str(m.landed_state))}.get(t)
                if ev is not None:
                    try:
                        key, val = ev()
                    except ValueError:
                        key, val = "mode", f"custom {m.custom_mode}"
                    if self._last.get(key) != val:
                        self._last[key] = val
                        self.events.append((self.c.t_boot_s, f"{key} {val}"))
            return bool(pred(m))
        return f

    def __str__(self) -> str:
        texts, _ = reassemble(self.c.texts)
        return ("\n  ".join([""] + [f"{t:7.2f} s {e}" for t, e in self.events])
                + "\n  texts: " + " | ".join(texts[-15:]))


def _local_z(c: Client) -> float:
    m = c.wait(lambda m: m.get_type() == "LOCAL_POSITION_NED", 2.0)
    assert m is not None
    return float(m.z)


def _target_z(c: Client) -> float:
    """z of the position setpoint the autopilot flies to (POSITION_TARGET_LOCAL_NED, NED m): the
    take-off target in the estimator's own frame, free of its drift against home."""
    m = c.wait(lambda m: m.get_type() == "POSITION_TARGET_LOCAL_NED" and math.isfinite(m.z), 4.0)
    assert m is not None
    return float(m.z)


def _home(c: Client) -> Any:
    ack = c.command(M.MAV_CMD_GET_HOME_POSITION)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    h = c.wait(lambda m: m.get_type() == "HOME_POSITION", 3.0)
    assert h is not None
    return h


def _rel_alt(c: Client) -> float:
    m = c.wait(lambda m: m.get_type() == "GLOBAL_POSITION_INT", 2.0)
    assert m is not None
    return m.relative_alt / 1000.0


# == identity and handshake ========================================================================
def test_heartbeat_identity(client: Client) -> None:
    hb = client.heartbeat()
    assert hb.autopilot == M.MAV_AUTOPILOT_PX4 and hb.type == M.MAV_TYPE_QUADROTOR
    mode = pm.Px4Mode.from_custom_mode(hb.custom_mode)
    assert hb.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert not hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    if mode.main is pm.MainMode.AUTO:  # PX4 sets these from vehicle_control_mode in AUTO modes
        want = M.MAV_MODE_FLAG_AUTO_ENABLED | M.MAV_MODE_FLAG_GUIDED_ENABLED | M.MAV_MODE_FLAG_STABILIZE_ENABLED
        assert hb.base_mode & want == want
    assert hb.system_status == M.MAV_STATE_STANDBY


def test_autopilot_version_capabilities(client: Client) -> None:
    ack = client.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    av = client.wait(lambda m: m.get_type() == "AUTOPILOT_VERSION", 3.0)
    assert av is not None
    for bit in ("MISSION_FLOAT", "MISSION_INT", "PARAM_FLOAT", "COMMAND_INT", "PARAM_ENCODE_BYTEWISE", "FTP",
                "SET_POSITION_TARGET_LOCAL_NED", "MAVLINK2", "MISSION_FENCE", "MISSION_RALLY"):
        assert av.capabilities & getattr(M, f"MAV_PROTOCOL_CAPABILITY_{bit}"), bit


def test_protocol_version(client: Client) -> None:
    ack = client.command(M.MAV_CMD_REQUEST_MESSAGE, 300)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    pv = client.wait(lambda m: m.get_type() == "PROTOCOL_VERSION", 3.0)
    assert pv is not None and pv.version == 200 and pv.max_version >= 200


def test_component_0_commands_answered(client: Client) -> None:
    ack = client.command(M.MAV_CMD_GET_HOME_POSITION, comp=0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HOME_POSITION", 3.0) is not None
    ack = client.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, comp=0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED


def test_unknown_command_unsupported(client: Client) -> None:
    for comp in (1, 0):
        ack = client.command(USER_1, comp=comp)
        assert ack is not None and ack.result == M.MAV_RESULT_UNSUPPORTED, comp


def test_do_land_start_without_mission(client: Client) -> None:
    ack = client.command(M.MAV_CMD_DO_LAND_START, comp=0)
    assert ack is not None and ack.result == 6  # MAV_RESULT_CANCELLED


# == telemetry =====================================================================================
def test_telemetry_present(client: Client) -> None:
    want = {"BATTERY_STATUS", "VFR_HUD", "ALTITUDE", "ESTIMATOR_STATUS", "SYS_STATUS", "EXTENDED_SYS_STATE",
            "GLOBAL_POSITION_INT", "LOCAL_POSITION_NED", "ATTITUDE", "HOME_POSITION", "GPS_RAW_INT"}
    got = {m.get_type() for m in client.collect(6.0)}
    assert want <= got, sorted(want - got)


def test_prearm_bit_on_ground(client: Client) -> None:
    m = client.wait(lambda m: m.get_type() == "SYS_STATUS", 3.0)
    assert m is not None and m.onboard_control_sensors_health & M.MAV_SYS_STATUS_PREARM_CHECK


def test_set_and_get_message_interval(client: Client) -> None:
    ack = client.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_ALTITUDE, 200_000)  # 5 Hz
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    client.collect(1.0)
    alt = client.collect(6.0, ["ALTITUDE"])
    t = np.array([m.time_usec for m in alt], float) * 1e-6
    assert len(t) >= 5
    rate = (len(t) - 1) / (t[-1] - t[0])
    assert 4.0 <= rate <= 6.0, rate
    ack = client.command(M.MAV_CMD_GET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_ALTITUDE)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    mi = client.wait(lambda m: m.get_type() == "MESSAGE_INTERVAL" and m.message_id == M.MAVLINK_MSG_ID_ALTITUDE, 3.0)
    assert mi is not None and abs(mi.interval_us - 200_000) <= 1000
    ack = client.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_ALTITUDE, -1)  # stop
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    client.collect(1.0)
    assert client.collect(4.0, ["ALTITUDE"]) == []


def test_heartbeat_interval_refused(client: Client) -> None:
    ack = client.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_HEARTBEAT, 100_000)
    assert ack is not None and ack.result == M.MAV_RESULT_FAILED


def test_statustext_chunks_reassemble(client: Client) -> None:
    """A refused ARM (param1 outside {0, 1}) makes the autopilot explain itself in a STATUSTEXT;
    every STATUSTEXT reassembles (MAVLink 2 id / chunk_seq) into complete text."""
    client.collect(4.0)  # PX4 sends STATUSTEXT only to a ground station it has seen heartbeat a while
    client.mav.command_long_send(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 5, 0, 0, 0, 0, 0, 0)
    client.collect(3.0)
    texts, problems = reassemble(client.texts)
    assert problems == []
    assert any("ARM" in t and "param" in t.lower() for t in texts), texts


# == parameters ====================================================================================
def test_param_names_types(client: Client) -> None:
    m = client.param_read("MIS_TAKEOFF_ALT")
    assert m is not None and m.param_type == M.MAV_PARAM_TYPE_REAL32 and m.param_value == pytest.approx(2.5)
    m = client.param_read("COM_OF_LOSS_T")
    assert m is not None and m.param_type == M.MAV_PARAM_TYPE_REAL32
    m = client.param_read("COM_OBL_RC_ACT")
    assert m is not None and m.param_type == M.MAV_PARAM_TYPE_INT32
    assert 0 <= struct.unpack("<i", struct.pack("<f", m.param_value))[0] <= 7  # byte-wise INT32


def test_param_set_in_range(client: Client) -> None:
    m = client.param_set("MIS_TAKEOFF_ALT", 4.0)
    assert m is not None and m.get_type() == "PARAM_VALUE" and m.param_value == pytest.approx(4.0)
    assert client.param_read("MIS_TAKEOFF_ALT").param_value == pytest.approx(4.0)


def test_param_set_unknown_errors(client: Client) -> None:
    m = client.param_set("NO_SUCH_PARAM", 1.0)
    assert m is not None and m.get_type() == "PARAM_ERROR" and m.error == M.MAV_PARAM_ERROR_DOES_NOT_EXIST


@pytest.mark.px4_difference("PX4 stores any value (no range check on PARAM_SET): MPC_LAND_SPEED = -5 is "
                            "echoed and read back as -5")
def test_param_set_out_of_range_refused(client: Client) -> None:
    m = client.param_set("MPC_LAND_SPEED", -5.0)
    assert m is not None
    after = client.param_read("MPC_LAND_SPEED")
    assert after is not None and after.param_value == pytest.approx(0.7)


# == MAVLink FTP ===================================================================================
def _ftp(c: Client, seq: int, opcode: int, path: bytes = b"") -> Any:
    payload = struct.pack("<HBBBBBBI", seq, 0, opcode, len(path), 0, 0, 0, 0) + path
    c.mav.file_transfer_protocol_send(0, 1, 1, list(payload) + [0] * (251 - len(payload)))
    return c.wait(lambda m: m.get_type() == "FILE_TRANSFER_PROTOCOL", 2.0)


def test_ftp_answers_at_once(client: Client) -> None:
    """MAVProxy's parameter download first opens @PARAM/param.pck over FTP: the answer (a NAK on
    PX4) must come at once so that it falls back to PARAM_REQUEST_LIST without timeouts."""
    t0 = time.monotonic()
    r = _ftp(client, 10, 4, b"@PARAM/param.pck?withdefaults=1")  # OpenFileRO
    assert r is not None and time.monotonic() - t0 < 2.0
    seq, _s, op, size, req, *_ = struct.unpack("<HBBBBBBI", bytes(r.payload[:12]))
    assert op == 129 and req == 4 and seq == 11 and size >= 1  # NAK of OpenFileRO
    assert r.payload[12] in (2, 10)  # FailErrno (ENOENT) or FileNotFound
    r = _ftp(client, 20, 99)  # no such opcode
    assert r is not None
    _seq, _s, op, _size, req, *_ = struct.unpack("<HBBBBBBI", bytes(r.payload[:12]))
    assert op == 129 and r.payload[12] == 7  # UnknownCommand


def test_param_download_after_ftp_nak(client: Client) -> None:
    _ftp(client, 1, 4, b"@PARAM/param.pck")
    client.mav.param_request_list_send(1, 1)
    vals = client.collect(8.0, ["PARAM_VALUE"])
    assert vals, "no PARAM_VALUE"
    count = vals[0].param_count
    names = {v.param_id for v in vals}
    assert len(names) >= min(count, 10)
    assert "MIS_TAKEOFF_ALT" in names and "COM_OF_LOSS_T" in names


# == commands with bad parameters ==================================================================
@pytest.mark.px4_difference("PX4 rounds param1 with lroundf: inf and NaN are ACCEPTED (as disarm); 5 gets "
                            "the STATUSTEXT 'Unsupported ARM_DISARM param' and no COMMAND_ACK")
def test_arm_param_must_be_0_or_1(client: Client) -> None:
    for bad in (math.inf, 5.0, NAN):
        ack = client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, bad, tries=1)
        assert ack is not None and ack.result == M.MAV_RESULT_DENIED, bad
    assert not client.armed()


@pytest.mark.px4_difference("PX4 ACCEPTS param7 = 1e30 m AMSL as the take-off target and climbs towards it "
                            "in AUTO.TAKEOFF")
def test_takeoff_altitude_bounded(client: Client) -> None:
    ack = client.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, 1e30)
    assert ack is not None and ack.result == M.MAV_RESULT_DENIED


@pytest.mark.px4_difference("PX4 answers DO_SET_MODE with an unknown custom main mode (99) ACCEPTED")
def test_set_mode_unknown_mode_refused(client: Client) -> None:
    ack = client.command(M.MAV_CMD_DO_SET_MODE, 1, 99, 0)
    assert ack is not None and ack.result != M.MAV_RESULT_ACCEPTED
    assert pm.Px4Mode.from_custom_mode(client.mode()).main is not None


# == missions ======================================================================================
def _plan(b: Backend, alt: float = 8.0) -> list[tuple[Any, ...]]:
    la, lo = _ll(b, 15.0, 0.0)
    lb, lob = _ll(b, 15.0, 12.0)
    return [
        (REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, la, lo, alt),
        (MIS, M.MAV_CMD_DO_CHANGE_SPEED, 1, 4.0, -1, 0, 0, 0, 0),
        (MIS, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, 5.0, 0, 1, 0, 0, 0, 0),
        (MIS, M.MAV_CMD_DO_MOUNT_CONTROL, -90, 0, 0, 0, 0, 0, M.MAV_MOUNT_MODE_MAVLINK_TARGETING),
        (MIS, M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, -90, 0, NAN, NAN, 0, 0, 0),
        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, la, lo, alt),
        (MIS, M.MAV_CMD_IMAGE_START_CAPTURE, 0, 1.0, 0, 0, 0, 0, 0),
        (MIS, M.MAV_CMD_NAV_DELAY, 1.0, -1, -1, -1, 0, 0, 0),
        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, lb, lob, alt),
        (MIS, M.MAV_CMD_NAV_RETURN_TO_LAUNCH, 0, 0, 0, 0, 0, 0, 0),
    ]


def test_mission_items_accepted(client: Client, backend: Backend) -> None:
    plan = _plan(backend)
    ack = client.upload(plan)
    assert ack is not None and ack.type == M.MAV_MISSION_ACCEPTED, ack
    client.mav.mission_request_list_send(1, 1, 0)
    cnt = client.wait(lambda m: m.get_type() == "MISSION_COUNT", 3.0)
    assert cnt is not None and cnt.count == len(plan)
    for seq in (0, 1):  # PX4 serves a download in order
        client.mav.mission_request_int_send(1, 1, seq, 0)
        it = client.wait(lambda m, seq=seq: m.get_type() == "MISSION_ITEM_INT" and m.seq == seq, 3.0)
    assert it is not None and it.command == M.MAV_CMD_DO_CHANGE_SPEED and it.param2 == pytest.approx(4.0)
    client.mav.mission_ack_send(1, 1, 0, 0)


def test_mission_unknown_command_unsupported(client: Client, backend: Backend) -> None:
    la, lo = _ll(backend, 10, 0)
    ack = client.upload([(REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, la, lo, 5), (MIS, USER_1, 0, 0, 0, 0, 0, 0, 0)])
    assert ack is not None and ack.type == M.MAV_MISSION_UNSUPPORTED


def test_mission_do_item_in_global_frame_unsupported(client: Client, backend: Backend) -> None:
    ack = client.upload([(REL, M.MAV_CMD_DO_CHANGE_SPEED, 1, 4.0, -1, 0, 0, 0, 0)])
    assert ack is not None and ack.type == M.MAV_MISSION_UNSUPPORTED


@pytest.mark.px4_difference("PX4 does not refuse latitude 95 deg at upload with MAV_MISSION_INVALID_PARAM5_X "
                            "(it checks coordinates later, in its mission feasibility checker)")
def test_mission_bad_coordinates_rejected_at_upload(client: Client, backend: Backend) -> None:
    la, lo = _ll(backend, 10, 0)
    ack = client.upload([(REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, 95 * 10**7, lo, 5)])
    assert ack is not None and ack.type == M.MAV_MISSION_INVALID_PARAM5_X
    ack = client.upload([(REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, la, lo, NAN)])
    assert ack is not None and ack.type == M.MAV_MISSION_INVALID_PARAM7


def test_mission_start_without_mission_denied(client: Client) -> None:
    client.upload([])
    ack = client.command(M.MAV_CMD_MISSION_START, 0, 0)
    assert ack is not None and ack.result == M.MAV_RESULT_DENIED
    assert not client.armed()


# == flying ========================================================================================
def test_arm_takeoff_default_altitude(client: Client) -> None:
    z0 = _local_z(client)
    ack = client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    ack = client.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, NAN)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.TAKEOFF.custom_mode, 5.0) is not None
    loiter = client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                         and m.custom_mode == pm.LOITER.custom_mode, 30.0)
    assert loiter is not None, "no AUTO.LOITER after the take-off"
    client.collect(2.0)
    assert _target_z(client) == pytest.approx(z0 - 2.5, abs=0.3)  # MIS_TAKEOFF_ALT above the vehicle
    assert _local_z(client) == pytest.approx(z0 - 2.5, abs=0.6)


def test_takeoff_amsl_below_vehicle_does_not_climb(client: Client) -> None:
    """MAVProxy's ``takeoff 10`` sends param7 = 10, which PX4 reads as AMSL: far below home here,
    so the target is raised to the vehicle's altitude ("Already higher than takeoff altitude")."""
    z0 = _local_z(client)
    client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    ack = client.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, 10.0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    client.collect(6.0)
    assert z0 - _local_z(client) < 1.0  # no climb (MIS_TAKEOFF_ALT would be 2.5 m)
    texts, _ = reassemble(client.texts)
    assert any("higher than takeoff altitude" in t.lower() for t in texts), texts


def test_mission_from_the_ground(client: Client, backend: Backend) -> None:
    """MAVSDK's canonical flow: upload, arm, switch to AUTO.MISSION on the ground: the vehicle
    takes off and flies the items, reporting MISSION_ITEM_REACHED."""
    la, lo = _ll(backend, 12.0, 0.0)
    lb, lob = _ll(backend, 12.0, 8.0)
    plan = [(REL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, la, lo, 6.0),
            (MIS, M.MAV_CMD_DO_CHANGE_SPEED, 1, 3.0, -1, 0, 0, 0, 0),
            (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, lb, lob, 6.0)]
    ack = client.upload(plan)
    assert ack is not None and ack.type == M.MAV_MISSION_ACCEPTED
    ack = client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    ack = client.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(pm.MISSION))
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    trace = _Trace(client)
    last = client.wait(trace.watching(lambda m: m.get_type() == "MISSION_ITEM_REACHED" and m.seq == 2), 60.0)
    assert last is not None, f"the last waypoint was not reached:{trace}"


def test_mission_start_arms_and_flies(client: Client, backend: Backend) -> None:
    la, lo = _ll(backend, 10.0, 0.0)
    ack = client.upload([(REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, la, lo, 5.0),
                         (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, la, lo, 5.0)])
    assert ack is not None and ack.type == M.MAV_MISSION_ACCEPTED
    client.collect(2.0)  # PX4's navigator checks the new mission before MISSION_START can use it
    ack = client.command(M.MAV_CMD_MISSION_START, 0, 0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.base_mode & 128, 5.0) is not None
    assert client.wait(lambda m: m.get_type() == "MISSION_ITEM_REACHED" and m.seq == 1, 40.0)


def _airborne(client: Client) -> None:
    ack = client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    ack = client.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, NAN)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "EXTENDED_SYS_STATE" and m.landed_state == M.MAV_LANDED_STATE_IN_AIR,
                       30.0) is not None
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.LOITER.custom_mode, 30.0) is not None


def _stream_until(client: Client, z: float, pred: Any, sim_s: float) -> Any:
    """Stream a position setpoint (LOCAL_NED, z m) at 20 Hz wall until pred(msg); None after
    ``sim_s`` with ``Client.wait``'s margin in the autopilot's clock (wall bound 3x that)."""
    running = client.window(sim_s)
    last = 0.0
    while running():
        if time.monotonic() - last > 0.05:
            last = time.monotonic()
            client.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0b110111111000,
                                                          0, 0, z, 0, 0, 0, 0, 0, 0, 0, 0)
        m = client.recv(0.01)
        if m is not None and pred(m):
            return m
    return None


@pytest.mark.px4_difference("PX4 ACKs DO_SET_MODE OFFBOARD without a setpoint stream ACCEPTED, says "
                            "'Switching to Offboard is currently not available' and stays in its mode")
def test_offboard_without_stream_refused(client: Client) -> None:
    ack = client.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(pm.OFFBOARD))
    assert ack is not None and ack.result == M.MAV_RESULT_TEMPORARILY_REJECTED


@pytest.mark.parametrize("action, after", [(5, pm.LOITER), (0, pm.RTL)])
def test_offboard_stream_then_loss_action(client: Client, action: int, after: pm.Px4Mode) -> None:
    """Without a stream OFFBOARD is not entered; with one it is; on loss of the stream
    (COM_OF_LOSS_T) the vehicle does COM_OBL_RC_ACT: 5 holds (AUTO.LOITER), 0 (PX4's default,
    Position mode, unavailable without RC) returns (AUTO.RTL)."""
    m = client.param_set("COM_OBL_RC_ACT", action, M.MAV_PARAM_TYPE_INT32)
    assert m is not None and m.get_type() == "PARAM_VALUE"
    _airborne(client)
    client.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(pm.OFFBOARD))
    assert pm.Px4Mode.from_custom_mode(client.mode()) == pm.LOITER
    _stream_until(client, -5.0, lambda m: False, 2.0)
    client.mav.command_long_send(1, 1, M.MAV_CMD_DO_SET_MODE, 0, *pm.set_mode_params(pm.OFFBOARD), 0, 0, 0, 0)
    hb = _stream_until(client, -5.0, lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.OFFBOARD.custom_mode, 5.0)
    assert hb is not None, "OFFBOARD not entered with a stream"
    assert _stream_until(client, -5.0, lambda m: m.get_type() == "LOCAL_POSITION_NED" and abs(m.z + 5.0) < 0.5, 20.0)
    hold = client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode != pm.OFFBOARD.custom_mode, 10.0)
    assert hold is not None and pm.Px4Mode.from_custom_mode(hold.custom_mode) == after


def test_reposition_in_the_air(client: Client, backend: Backend) -> None:
    _airborne(client)
    la, lo = _ll(backend, 8.0, 0.0)
    ack = client.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, la / 1e7, lo / 1e7, backend.home[2] + 4.0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    near = client.wait(lambda m: m.get_type() == "LOCAL_POSITION_NED" and abs(m.x - 8.0) < 1.0 and abs(m.z + 4.0) < 1.0,
                       25.0)
    assert near is not None, "did not reach the reposition target"
    assert pm.Px4Mode.from_custom_mode(client.mode()) == pm.LOITER


def test_set_mode_message_acked(client: Client) -> None:
    client.mav.set_mode_send(1, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, pm.LAND.custom_mode)
    ack = client.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_DO_SET_MODE, 3.0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.LAND.custom_mode, 3.0) is not None
    ack = client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)  # PX4 prevents arming in AUTO.LAND
    assert ack is not None and ack.result == M.MAV_RESULT_TEMPORARILY_REJECTED


def test_land_then_auto_disarm(client: Client) -> None:
    _airborne(client)
    ack = client.command(M.MAV_CMD_NAV_LAND)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "EXTENDED_SYS_STATE" and m.landed_state == M.MAV_LANDED_STATE_ON_GROUND,
                       30.0) is not None
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED, 10.0) is not None


# == what the project's companion does ==============================================================
def test_takeoff_to_amsl_altitude(client: Client, backend: Backend) -> None:
    """The companion's take-off: NAV_TAKEOFF with param7 in m AMSL (home + 6 m): the target in
    the local frame is HOME_POSITION's z less the 6 m (PX4's home altitude is its estimate's)."""
    home = _home(client)
    assert client.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
    home = _home(client)  # PX4 sets home again at arming
    target_amsl = round(home.altitude / 1000.0) + 6.0
    ack = client.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, NAN, NAN, target_amsl)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.TAKEOFF.custom_mode, 5.0) is not None
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and m.custom_mode == pm.LOITER.custom_mode, 40.0) is not None
    client.collect(2.0)
    want_z = home.z - (target_amsl - home.altitude / 1000.0)
    assert _target_z(client) == pytest.approx(want_z, abs=0.3)
    assert _local_z(client) == pytest.approx(want_z, abs=0.7)


def test_companion_style_mission_global_frame(client: Client, backend: Backend) -> None:
    """The companion's orthophoto leg: one NAV_WAYPOINT in MAV_FRAME_GLOBAL (AMSL) sent as
    MISSION_ITEM_INT, AUTO.MISSION in the air, MISSION_ITEM_REACHED for it."""
    _airborne(client)
    la, lo = _ll(backend, 8.0, 4.0)
    ack = client.upload([(M.MAV_FRAME_GLOBAL, M.MAV_CMD_NAV_WAYPOINT, 0, 1.0, 0, NAN, la, lo, backend.home[2] + 4.0)])
    assert ack is not None and ack.type == M.MAV_MISSION_ACCEPTED
    client.collect(1.0)
    ack = client.command(M.MAV_CMD_DO_SET_MODE, *pm.set_mode_params(pm.MISSION))
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "MISSION_ITEM_REACHED" and m.seq == 0, 30.0) is not None
    p = client.wait(lambda m: m.get_type() == "LOCAL_POSITION_NED", 2.0)
    assert p is not None and math.hypot(p.x - 8.0, p.y - 4.0) < 2.0 and abs(p.z + 4.0) < 1.0


def test_rtl_returns_home_and_lands(client: Client, backend: Backend) -> None:
    m = client.param_set("RTL_RETURN_ALT", 6.0)
    assert m is not None and m.get_type() == "PARAM_VALUE"
    _airborne(client)
    la, lo = _ll(backend, 10.0, 0.0)
    ack = client.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, la / 1e7, lo / 1e7, backend.home[2] + 4.0)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "LOCAL_POSITION_NED" and abs(m.x - 10.0) < 1.0, 25.0) is not None
    ack = client.command(M.MAV_CMD_NAV_RETURN_TO_LAUNCH)
    assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
    assert client.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1
                       and not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED, 60.0) is not None
    p = client.wait(lambda m: m.get_type() == "LOCAL_POSITION_NED", 2.0)
    on_ground = client.wait(lambda m: m.get_type() == "EXTENDED_SYS_STATE", 2.0)
    assert on_ground is not None and on_ground.landed_state == M.MAV_LANDED_STATE_ON_GROUND
    # home within the landing's spread; the height is the estimator's, which on PX4 (SIH's
    # barometer) wanders by about +-0.6 m on the ground after a flight, so it is bounded loosely
    assert p is not None and math.hypot(p.x, p.y) < 1.5 and abs(p.z) < 1.0, (p.x, p.y, p.z)
