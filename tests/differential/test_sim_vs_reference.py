"""The C simulation loop against the float64 reference integrated by scipy's solve_ivp, and the
C ray caster against sphere tracing of the scene's distance function."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bambi_fw.sim import (
    Box,
    Cylinder,
    LidarParams,
    Member,
    SimParams,
    Setpoint,
    Simulator,
    World,
)
from bambi_fw.sim._simcore import ffi, lib
from bambi_fw.sim.reference import PositionControlRef, plant_rhs, sphere_trace, thrust_to_command


def reference_run(p: SimParams, start: np.ndarray, sp: Setpoint, n_ticks: int) -> np.ndarray:
    """Positions at each FCU tick: float64 PositionControl + solve_ivp between ticks (ZOH)."""
    v, f = p.vehicle, p.fcu
    dt = 1.0 / f.rate_hz
    x = np.concatenate([start, np.zeros(3), [0.0, 0.0, 1.0], [0.0, v.hover_omega_rad_s]])
    pc = PositionControlRef(f, v.hover_thrust)
    vel_dot = np.zeros(3)
    prev_vel = np.zeros(3)
    alpha = dt / (dt + 1.0 / (2 * math.pi * f.veld_lp_hz))
    pos_sp, vel_ff, acc_ff = (np.array(a, dtype=float) for a in (sp.pos_ned_m, sp.vel_ned_m_s, sp.acc_ned_m_s2))
    out = []
    for _ in range(n_ticks):
        out.append(x[:3].copy())
        vel = x[3:6]
        vel_dot = vel_dot + alpha * ((vel - prev_vel) / dt - vel_dot)
        prev_vel = vel.copy()
        thr = pc.update(pos_sp, vel_ff, acc_ff, x[:3], vel, vel_dot, dt)
        bz, om = thrust_to_command(v, thr)
        sol = solve_ivp(lambda _t, y: plant_rhs(v, y, bz, sp.yaw_rad, 0.0, om, np.zeros(3)),
                        (0.0, dt), x, rtol=1e-10, atol=1e-10, method="RK45")
        x = sol.y[:, -1]
        x[6:9] /= np.linalg.norm(x[6:9])
    return np.array(out)


@pytest.mark.parametrize(
    "target, vel_ff",
    [((6.0, -4.0, -12.0), (math.nan,) * 3),   # position step: saturates tilt and thrust margin
     ((2.0, 1.0, -10.0), (1.0, 0.5, 0.0))],   # position + velocity feed-forward
)
def test_closed_loop_matches_reference(target, vel_ff) -> None:
    # GIVEN the same plant, controller and setpoint WHEN flown 3 s THEN the paths agree
    p = SimParams(lidar=LidarParams(enabled=False))
    start = np.array([0.0, 0.0, -10.0])
    sp = Setpoint(pos_ned_m=target, vel_ned_m_s=vel_ff, yaw_rad=0.0)
    sim = Simulator(p, World(ground=False), None, start)
    sim.set_setpoint(sp)
    r = sim.run(None, 3.0, log_rate_hz=p.fcu.rate_hz)
    ref = reference_run(p, start, sp, len(r.t_s))
    err = np.abs(r.vec("pos") - ref).max()
    travelled = np.abs(ref - start).max()
    assert travelled > 1.0  # the comparison covers a real manoeuvre
    # float32 FCU and fixed-step RK4 (1 ms) against float64 + adaptive RK45 (1e-10)
    assert err < 1e-4, err


def _c_world(w: World):
    return w.to_c(ffi)


def test_raycast_matches_sphere_tracing() -> None:
    world = World(
        boxes=(Box((8.0, 3.0, -2.0), (2.0, 1.0, 2.0), 0.7),),
        cylinders=(Cylinder((-6.0, -4.0, 0.0), 0.8, 6.0),),
        members=(Member((0.0, 9.0, 0.0), (2.0, 7.0, -8.0), 0.15), Member((-8.0, 6.0, -3.0), (-3.0, 9.0, -3.0), 0.1)),
        ground=True,
    )
    cw, keep = _c_world(world)
    rng = np.random.default_rng(7)
    checked_hits = 0
    for _ in range(300):
        o = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-4, -1)])
        d = rng.normal(size=3)
        d[2] *= 0.3
        d /= np.linalg.norm(d)
        rng_out = ffi.new("double *")
        hit = lib.bf_sim_world_raycast(cw, list(o), list(d), 20.0, rng_out)
        ref = sphere_trace(world, o, d, 20.0, eps_m=1e-7)
        assert rng_out[0] == pytest.approx(ref, abs=2e-3), (o, d)
        assert bool(hit) == (ref < 20.0 - 1e-6)
        checked_hits += bool(hit)
    assert checked_hits > 50
    del keep


def test_clearance_matches_reference() -> None:
    from bambi_fw.sim.reference import world_clearance

    world = World(boxes=(Box((8.0, 3.0, -2.0), (2.0, 1.0, 2.0), 0.7),),
                  cylinders=(Cylinder((-6.0, -4.0, 0.0), 0.8, 6.0),),
                  members=(Member((0.0, 9.0, 0.0), (2.0, 7.0, -8.0), 0.15),))
    cw, keep = _c_world(world)
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = rng.uniform([-12, -10, -9], [12, 12, 0])
        assert lib.bf_sim_world_clearance(cw, list(p)) == pytest.approx(world_clearance(world, p), abs=1e-5)
    del keep
