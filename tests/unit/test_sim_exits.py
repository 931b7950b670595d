"""Every way a simulator run ends, each produced by a run built to end that way.

COLLISION and RUNNING are everyday results (the scenario tests); here: GROUND (flown into the
ground plane), INVALID_SETPOINT (a track row PX4's PositionControl::_inputValid refuses, which
only a caller of the C core that skips the Python checks can hand over: the array is changed
after the track was checked) and NONFINITE (a state beyond the double range).
"""

from __future__ import annotations

import numpy as np
import pytest

from bambi_fw.sim import Simulator, World
from bambi_fw.sim.errors import SimConfigError
from bambi_fw.sim.setpoints import Setpoint, SetpointTrack
from bambi_fw.sim.simulator import ExitStatus

RATE_HZ = 50.0


def _hold(n: int, down_m: float = -10.0) -> np.ndarray:
    return np.tile([0.0, 0.0, down_m], (n, 1))


def test_descending_through_the_ground_ends_ground() -> None:
    # GIVEN hover at 10 m and a setpoint 5 m below the ground plane
    r = Simulator().run(SetpointTrack(RATE_HZ, pos_ned_m=_hold(500, down_m=5.0)), 20.0)
    # THEN the run ends GROUND, once the vehicle is below down = 0, before the time is up
    assert r.exit_status is ExitStatus.GROUND
    assert 0.0 < r.sim_time_s < 20.0
    assert r.log["pos_d"][-1] > -0.5


def test_without_ground_the_same_descent_keeps_running() -> None:
    r = Simulator(world=World(ground=False)).run(SetpointTrack(RATE_HZ, pos_ned_m=_hold(500, down_m=5.0)), 10.0)
    assert r.exit_status is ExitStatus.RUNNING and r.sim_time_s == pytest.approx(10.0)


@pytest.mark.parametrize("row", [100, 250])
def test_a_row_px4_would_refuse_ends_invalid_setpoint_at_that_row(row: int) -> None:
    # GIVEN a checked hold track, then north without east in one row (PX4 wants x/y in pairs)
    tr = SetpointTrack(RATE_HZ, pos_ned_m=_hold(500))
    tr.pos_ned_m[row, 1] = np.nan
    r = Simulator().run(tr, 9.0)
    # THEN the run stops when that row becomes the setpoint: row / rate
    assert r.exit_status is ExitStatus.INVALID_SETPOINT
    assert r.sim_time_s == pytest.approx(row / RATE_HZ, abs=1e-9)


def test_the_python_side_refuses_that_row_itself() -> None:
    pos = _hold(10)
    pos[3, 1] = np.nan
    with pytest.raises(SimConfigError, match="north/east together"):
        SetpointTrack(RATE_HZ, pos_ned_m=pos)


def test_a_state_beyond_the_double_range_ends_nonfinite_at_the_first_step() -> None:
    # GIVEN a start speed at the top of the double range (1.7e308 m/s north)
    s = Simulator(start_vel_ned_m_s=(1.7e308, 0.0, 0.0), world=World(ground=False))
    s.set_setpoint(Setpoint(pos_ned_m=(0.0, 0.0, -10.0)))
    # WHEN one physics step is taken THEN the state overflows and the run ends NONFINITE
    assert s.step(0.1) is ExitStatus.NONFINITE
    assert s.t_s == pytest.approx(s.params.env.dt_us * 1e-6)
    # AND a large but representable speed does not (the check is not a speed limit)
    s2 = Simulator(start_vel_ned_m_s=(1e300, 0.0, 0.0), world=World(ground=False))
    s2.set_setpoint(Setpoint(pos_ned_m=(0.0, 0.0, -10.0)))
    assert s2.step(0.1) is ExitStatus.RUNNING
