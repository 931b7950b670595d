"""Closed-loop physics checks against closed-form or independently solved equilibria."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from bambi_fw.sim import (
    Box,
    EnvironmentParams,
    ExitStatus,
    FcuParams,
    LidarParams,
    SimParams,
    Setpoint,
    SetpointTrack,
    Simulator,
    World,
    avoidance_params_for,
    simulate,
)
from bambi_fw.sim.params import GRAVITY_M_S2

NO_LIDAR = SimParams(lidar=LidarParams(enabled=False))


def test_hover_equilibrium() -> None:
    # GIVEN hover at 10 m WHEN held 5 s THEN the motors sit at sqrt(m g / (4 k)) and it stays put
    sim = Simulator(NO_LIDAR, start_pos_ned_m=(0.0, 0.0, -10.0))
    sim.set_setpoint(Setpoint(pos_ned_m=(0.0, 0.0, -10.0), yaw_rad=0.0))
    sim.step(5.0)
    s = sim.state
    v = NO_LIDAR.vehicle
    assert s.omega_rad_s == pytest.approx(math.sqrt(v.mass_kg * GRAVITY_M_S2 / (4 * v.motor_constant_n_s2)), rel=1e-4)
    assert np.abs(s.pos_ned_m - [0, 0, -10]).max() < 1e-3


def _line(speed: float, rate_hz: float, duration_s: float, with_vel: bool) -> SetpointTrack:
    n = int(rate_hz * duration_s)
    t = np.arange(n) / rate_hz
    pos = np.column_stack([speed * t, np.zeros(n), np.full(n, -10.0)])
    vel = np.column_stack([np.full(n, speed), np.zeros(n), np.zeros(n)]) if with_vel else None
    return SetpointTrack(rate_hz, pos_ned_m=pos, vel_ned_m_s=vel, yaw_rad=np.zeros(n))


def test_position_only_lag_is_v_over_kp() -> None:
    # GIVEN a point moving at 4 m/s, position setpoints only, streamed at the FCU rate
    r = simulate(_line(4.0, 250.0, 60.0, False), params=NO_LIDAR)
    lag = r.log["pos_sp_n"] - r.log["pos_n"]
    # THEN the steady lag is v / MPC_XY_P = 4.21 m: the velocity integrator cancels drag.
    # (The thrust curve omega = 1000 u + 100 makes PX4's linear thrust model produce a little
    # more horizontal acceleration than asked; within 1 %.)
    assert lag[-2500:].mean() == pytest.approx(4.0 / 0.95, rel=0.01)
    assert r.log["vel_n"][-2500:].mean() == pytest.approx(4.0, abs=1e-3)


def test_drag_limited_tilt_in_steady_flight() -> None:
    # GIVEN steady 5 m/s WHEN cruising THEN tilt and rotor speed balance gravity and rotor drag:
    #   horizontal: T sin(th) = D v cos(th)^2, vertical: T cos(th) + D v sin(th) cos(th) = m g
    # with T = 4 k w^2 and D = 4 w c (independent solve of the plant's force balance)
    v = NO_LIDAR.vehicle
    r = simulate(_line(5.0, 50.0, 40.0, True), params=NO_LIDAR)

    def balance(z: np.ndarray) -> list[float]:
        th, w = z
        thrust, dcoef = 4 * v.motor_constant_n_s2 * w * w, 4 * w * v.rotor_drag_n_s_m_per_rad_s
        return [thrust * math.sin(th) - dcoef * 5.0 * math.cos(th) ** 2,
                thrust * math.cos(th) + dcoef * 5.0 * math.sin(th) * math.cos(th) - v.mass_kg * GRAVITY_M_S2]

    th, w = fsolve(balance, [0.1, 800.0])
    assert r.log["tilt"][-500:].mean() == pytest.approx(th, abs=math.radians(0.05))
    assert r.log["omega"][-500:].mean() == pytest.approx(w, rel=1e-3)
    assert math.degrees(th) == pytest.approx(10.5, abs=0.5)  # anchors: ~10.7 deg at 5 m/s


def test_same_seed_same_run_other_seed_other_run() -> None:
    env = EnvironmentParams(wind_ned_m_s=(2.0, -1.0, 0.0), gust_std_m_s=1.0, pos_noise_std_m=0.2,
                            vel_noise_std_m_s=0.05, seed=11)
    tr = _line(4.0, 50.0, 10.0, True)
    a = simulate(tr, params=SimParams(lidar=LidarParams(enabled=False), env=env))
    b = simulate(tr, params=SimParams(lidar=LidarParams(enabled=False), env=env))
    c = simulate(tr, params=SimParams(lidar=LidarParams(enabled=False),
                                      env=EnvironmentParams(**{**env.__dict__, "seed": 12})))
    assert np.array_equal(a.vec("pos"), b.vec("pos"))
    assert not np.array_equal(a.vec("pos"), c.vec("pos"))
    # the estimator error is there and has about the configured size
    est_err = a.vec("pos_est") - a.vec("pos")
    assert 0.05 < est_err[:, :2].std() < 0.4


def test_module_in_the_loop_stops_short_of_a_wall() -> None:
    # GIVEN a wall 15 m ahead and a goal behind it WHEN flying at 5 m/s
    wall = World(boxes=(Box((15.5, 0.0, -5.0), (0.5, 30.0, 5.0)),))
    # AUTO-mode cruise speed: PX4 limits the horizontal speed to 5 m/s
    p = SimParams(lidar=LidarParams.rplidar_thesis("spec"), fcu=FcuParams(xy_vel_max_m_s=5.0))
    goal = Setpoint(pos_ned_m=(30.0, 0.0, -2.0), yaw_rad=0.0)
    outcomes = {}
    for on in (False, True):
        av = avoidance_params_for(p.fcu, p.vehicle, gain=1.5, filter_cutoff_hz=3.0, approach_gain=1.0) if on else None
        sim = Simulator(p, wall, av, start_pos_ned_m=(0.0, 0.0, -2.0))
        sim.set_setpoint(goal)
        r = sim.run(None, 12.0)
        outcomes[on] = (r.exit_status, float(np.nanmin(r.log["clearance"])))
    # THEN without the module it hits the wall, with it the vehicle keeps its distance
    assert outcomes[False][0] is ExitStatus.COLLISION
    assert outcomes[True][0] is ExitStatus.RUNNING and outcomes[True][1] > 1.5


def test_stepping_api_matches_whole_run() -> None:
    # stepping 0.1 s at a time gives the same flight as one run over the same setpoint
    sp = Setpoint(pos_ned_m=(3.0, 2.0, -11.0), yaw_rad=0.3)
    a = Simulator(NO_LIDAR)
    a.set_setpoint(sp)
    for _ in range(30):
        a.step(0.1)
    b = Simulator(NO_LIDAR)
    b.set_setpoint(sp)
    b.run(None, 3.0)
    assert np.array_equal(a.state.pos_ned_m, b.state.pos_ned_m)
    assert a.state.t_s == pytest.approx(3.0)
