"""VehicleLink._service on a clock the test sets (the module's time.monotonic replaced), with
what it sends recorded in place of the pymavlink send calls: the HEARTBEAT once a second,
each command's retries ``timeout_s`` apart up to ``tries`` with its seven parameters, the
finished exchanges forgotten five seconds after their last send, and the mission upload's
MISSION_COUNT repeated after a silent second."""

from __future__ import annotations

import math
import os
import socket
import time
from types import SimpleNamespace
from typing import Any, Iterator

import pytest

os.environ.setdefault("MAVLINK20", "1")

from bambi_fw.companion import vehicle as vmod  # noqa: E402
from bambi_fw.companion.vehicle import VehicleLink  # noqa: E402
from bambi_fw.mavlink.dialect import dialect  # noqa: E402

M = dialect()


class Recorder:
    """Stands in for the link's send calls: (name, args) in order."""

    def __init__(self, link: VehicleLink) -> None:
        self.sent: list[tuple[str, tuple[Any, ...]]] = []
        for name in ("heartbeat_send", "command_long_send", "mission_count_send"):
            setattr(link.mav, name, self._rec(name))

    def _rec(self, name: str) -> Any:
        return lambda *args: self.sent.append((name, args))

    def of(self, name: str) -> list[tuple[Any, ...]]:
        return [a for n, a in self.sent if n == name]


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> SimpleNamespace:
    c = SimpleNamespace(t=1000.0)
    monkeypatch.setattr(vmod, "time", SimpleNamespace(monotonic=lambda: c.t, monotonic_ns=time.monotonic_ns))
    return c


@pytest.fixture
def link(clock: SimpleNamespace) -> Iterator[tuple[VehicleLink, Recorder]]:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    lk = VehicleLink(f"udpout:127.0.0.1:{s.getsockname()[1]}")
    yield lk, Recorder(lk)
    lk.close()
    s.close()


def test_the_heartbeat_goes_out_once_a_second(link: tuple[VehicleLink, Recorder], clock: SimpleNamespace) -> None:
    lk, rec = link
    lk._service()
    assert len(rec.of("heartbeat_send")) == 1
    for dt in (0.5, 0.999):
        clock.t = 1000.0 + dt
        lk._service()
    assert len(rec.of("heartbeat_send")) == 1
    clock.t = 1001.0  # one second exactly
    lk._service()
    assert len(rec.of("heartbeat_send")) == 2


def test_the_heartbeat_carries_the_custom_mode_with_its_flag(link: tuple[VehicleLink, Recorder]) -> None:
    lk, rec = link
    lk.heartbeat_custom_mode = 0x0102_0305
    lk._service()
    assert rec.of("heartbeat_send")[-1] == (M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID,
                                            M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 0x0102_0305, M.MAV_STATE_ACTIVE)
    lk.heartbeat_custom_mode = 0
    lk.heartbeat_now()
    lk._service()
    assert rec.of("heartbeat_send")[-1] == (M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_AUTOPILOT_INVALID, 0, 0,
                                            M.MAV_STATE_ACTIVE)


def test_a_command_is_sent_at_once_then_retried_strictly_after_timeout_s_up_to_its_tries(
        link: tuple[VehicleLink, Recorder], clock: SimpleNamespace) -> None:
    lk, rec = link
    c = lk.command(M.MAV_CMD_DO_SET_MODE, 1.0, 4.0, 3.0, tries=3)
    sends = rec.of("command_long_send")
    # target (1, 1), the command, confirmation = try index, seven parameters zero-padded
    assert sends == [(1, 1, M.MAV_CMD_DO_SET_MODE, 0, 1.0, 4.0, 3.0, 0.0, 0.0, 0.0, 0.0)]
    assert (c.sent, c.t_sent) == (1, 1000.0)
    clock.t = 1001.0  # timeout_s exactly: not yet
    lk._service()
    assert len(rec.of("command_long_send")) == 1
    clock.t = 1001.01
    lk._service()
    assert [a[3] for a in rec.of("command_long_send")] == [0, 1] and c.sent == 2
    clock.t = 1002.02
    lk._service()
    clock.t = 1003.03
    lk._service()
    clock.t = 1010.0
    lk._service()
    assert [a[3] for a in rec.of("command_long_send")] == [0, 1, 2] and c.sent == 3, "three tries in all"


def test_an_answered_command_is_not_retried(link: tuple[VehicleLink, Recorder], clock: SimpleNamespace) -> None:
    lk, rec = link
    c = lk.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    c.result = M.MAV_RESULT_DENIED
    clock.t = 1005.0
    lk._service()
    assert len(rec.of("command_long_send")) == 1


def test_a_finished_exchange_is_forgotten_five_seconds_after_its_last_send(link: tuple[VehicleLink, Recorder],
                                                                           clock: SimpleNamespace) -> None:
    lk, _ = link
    c = lk.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
    c.result = M.MAV_RESULT_ACCEPTED
    for t in (1004.0, 1005.0):  # 5 s exactly: still kept
        clock.t = t
        lk._service()
        assert lk.commands == [c]
    clock.t = 1005.01
    lk._service()
    assert lk.commands == []


def test_an_unanswered_command_is_kept_until_done(link: tuple[VehicleLink, Recorder], clock: SimpleNamespace) -> None:
    lk, _ = link
    c = lk.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, tries=1)
    clock.t = 1001.0
    lk._service()
    assert lk.commands == [c] and not c.done  # its one try is out, its timeout not over
    clock.t = 1001.5
    lk._service()
    assert c.done and lk.commands == [c]
    clock.t = 1006.01
    lk._service()
    assert lk.commands == []


def test_a_silent_upload_repeats_the_count_after_more_than_a_second(link: tuple[VehicleLink, Recorder],
                                                                    clock: SimpleNamespace) -> None:
    lk, rec = link
    lk.upload_waypoints([(46.4, 11.4, 510.0), (46.41, 11.41, 510.0)])
    assert rec.of("mission_count_send") == [(1, 1, 2, 0)]
    clock.t = 1001.0  # one second exactly: not yet
    lk._service()
    assert len(rec.of("mission_count_send")) == 1
    clock.t = 1001.01
    lk._service()
    assert rec.of("mission_count_send") == [(1, 1, 2, 0)] * 2
    assert lk._upload is not None and lk._upload["tries"] == 2 and lk.upload_result is None
