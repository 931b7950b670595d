"""Readable float64 reference of the plant, the PX4 position controller and the ray caster.

Not used by the simulator: tests integrate this model with scipy's solve_ivp and compare it
with the C loop (a differential test), and sphere-trace the scene to check the C ray caster.
Same equations as native/sim, written independently and in plain numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bambi_fw.sim.params import GRAVITY_M_S2, FcuParams, VehicleParams
from bambi_fw.sim.world import Member, World

FloatArray = NDArray[np.float64]


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def plant_rhs(v: VehicleParams, x: FloatArray, body_z_sp: FloatArray, yaw_sp: float,
              yaw_rate_ff: float, omega_cmd: float, wind_ned: FloatArray) -> FloatArray:
    """dx/dt for x = [pos NED (3), vel NED (3), body z NED (3), yaw, rotor speed]."""
    vel, b, yaw, om = x[3:6], x[6:9], x[9], max(x[10], 0.0)
    thrust = v.n_rotors * v.motor_constant_n_s2 * om * om
    vr = vel - wind_ned
    v_perp = vr - np.dot(vr, b) * b
    acc = (-thrust * b - v.n_rotors * om * v.rotor_drag_n_s_m_per_rad_s * v_perp) / v.mass_kg
    acc = acc + np.array([0.0, 0.0, GRAVITY_M_S2])
    # great-circle first-order lag of the body z axis with a rate cap
    c = float(np.clip(np.dot(b, body_z_sp), -1.0, 1.0))
    t = body_z_sp - c * b
    st = float(np.linalg.norm(t))
    db = np.zeros(3)
    if st > 1e-12:
        rate = min(math.atan2(st, c) / v.tilt_tau_s, v.tilt_rate_max_rad_s)
        db = rate * t / st
    dyaw = float(np.clip(_wrap(yaw_sp - yaw) / v.yaw_tau_s + yaw_rate_ff, -v.yaw_rate_max_rad_s,
                         v.yaw_rate_max_rad_s))
    tau = v.motor_tau_up_s if omega_cmd >= x[10] else v.motor_tau_down_s
    return np.concatenate([vel, acc, db, [dyaw, (omega_cmd - x[10]) / tau]])


@dataclass
class PositionControlRef:
    """PX4 PositionControl in float64 (same structure as native/sim/bf_sim_fcu.c)."""

    p: FcuParams
    hover_thrust: float
    vel_int: FloatArray = field(default_factory=lambda: np.zeros(3))

    def update(self, pos_sp: FloatArray, vel_sp_ff: FloatArray, acc_ff: FloatArray, pos: FloatArray,
               vel: FloatArray, vel_dot: FloatArray, dt: float) -> FloatArray:
        p, g, h = self.p, GRAVITY_M_S2, self.hover_thrust
        kp = np.array([p.xy_p, p.xy_p, p.z_p])
        vsp_pos = (pos_sp - pos) * kp
        vel_sp = np.where(np.isfinite(vel_sp_ff), vel_sp_ff + np.nan_to_num(vsp_pos), vsp_pos)
        vsp_pos = np.nan_to_num(vsp_pos)
        v0, v1 = vsp_pos[:2], vel_sp[:2] - vsp_pos[:2]
        vel_sp[:2] = _constrain_xy(v0, v1, p.xy_vel_max_m_s)
        vel_sp[2] = min(max(vel_sp[2], -p.z_vel_max_up_m_s), p.z_vel_max_dn_m_s)
        self.vel_int[2] = min(max(self.vel_int[2], -g), g)
        ev = vel_sp - vel
        gp = np.array([p.xy_vel_p, p.xy_vel_p, p.z_vel_p])
        gi = np.array([p.xy_vel_i, p.xy_vel_i, p.z_vel_i])
        gd = np.array([p.xy_vel_d, p.xy_vel_d, p.z_vel_d])
        acc_pid = ev * gp + self.vel_int - vel_dot * gd
        acc_sp = np.where(np.isfinite(acc_ff), acc_ff + acc_pid, acc_pid)
        zsf = -g + (0.0 if p.acc_decouple else acc_sp[2])
        bz = np.array([-acc_sp[0], -acc_sp[1], -zsf])
        bz /= np.linalg.norm(bz)
        ang = min(math.acos(min(max(bz[2], -1.0), 1.0)), p.tilt_max_rad)
        rej = np.array([bz[0], bz[1], 0.0])
        if np.dot(rej, rej) < 1.1920929e-07:
            rej = np.array([1.0, 0.0, 0.0])
        bz = math.cos(ang) * np.array([0, 0, 1.0]) + math.sin(ang) * rej / np.linalg.norm(rej)
        thr_z = acc_sp[2] * h / g - h
        thr = bz * min(thr_z / bz[2], -p.thr_min)
        if (thr[2] >= -p.thr_min and ev[2] >= 0) or (thr[2] <= -p.thr_max and ev[2] <= 0):
            ev[2] = 0.0
        txy = math.hypot(thr[0], thr[1])
        alloc = min(txy, p.thr_xy_marg)
        thr[2] = max(thr[2], -math.sqrt(p.thr_max**2 - alloc**2))
        txy_max = math.sqrt(max(p.thr_max**2 - thr[2] ** 2, 0.0))
        if txy > txy_max:
            thr[:2] *= txy_max / txy
        prod = thr[:2] * g / h
        lim = prod if np.dot(acc_sp[:2], acc_sp[:2]) > np.dot(prod, prod) else acc_sp[:2]
        ev[:2] -= 2.0 / p.xy_vel_p * (acc_sp[:2] - lim)
        self.vel_int += np.nan_to_num(ev) * gi * dt
        return thr


def _constrain_xy(v0: FloatArray, v1: FloatArray, vmax: float) -> FloatArray:
    s = v0 + v1
    n0 = float(np.linalg.norm(v0))
    if np.linalg.norm(s) <= vmax:
        return s
    if n0 >= vmax or np.linalg.norm(v1 - v0) < 0.001:
        return v0 / n0 * vmax
    if n0 < 0.001:
        return v1 / np.linalg.norm(v1) * vmax
    u = v1 / np.linalg.norm(v1)
    m = float(np.dot(u, v0))
    c = float(np.dot(v0, v0)) - vmax * vmax
    return v0 + u * (-m + math.sqrt(m * m - c))


def thrust_to_command(v: VehicleParams, thr: FloatArray) -> tuple[FloatArray, float]:
    """Thrust setpoint (NED, normalised) -> (body z setpoint, rotor-speed command)."""
    n = float(np.linalg.norm(thr))
    bz = -thr / n if n > 1e-6 else np.array([0.0, 0.0, 1.0])
    u = min(n, 1.0)
    return bz, v.omega_idle_rad_s + u * (v.omega_max_rad_s - v.omega_idle_rad_s)


# -- scene distance functions and sphere tracing (independent of the C slab/quadric tests) ----
def world_clearance(world: World, p: FloatArray) -> float:
    """Distance from p (NED) to the nearest primitive, m; 0 inside."""
    best = math.inf
    for b in world.boxes:
        c, s = math.cos(b.yaw_rad), math.sin(b.yaw_rad)
        rel = p - np.array(b.center_ned_m)
        local = np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1], rel[2]])
        q = np.maximum(np.abs(local) - np.array(b.half_extent_m), 0.0)
        best = min(best, float(np.linalg.norm(q)))
    for cy in world.cylinders:
        er = max(math.hypot(p[0] - cy.base_ned_m[0], p[1] - cy.base_ned_m[1]) - cy.radius_m, 0.0)
        zb, zt = cy.base_ned_m[2], cy.base_ned_m[2] - cy.height_m
        ez = p[2] - zb if p[2] > zb else (zt - p[2] if p[2] < zt else 0.0)
        best = min(best, math.hypot(er, ez))
    for m in world.members:
        best = min(best, member_clearance(m, p))
    return best


def member_clearance(m: Member, p: FloatArray) -> float:
    """Distance from p (NED) to the surface of the bar m, m; 0 inside."""
    a, b = np.array(m.a_ned_m), np.array(m.b_ned_m)
    u = b - a
    sc = float(np.clip(np.dot(p - a, u) / np.dot(u, u), 0.0, 1.0))
    return max(float(np.linalg.norm(p - a - sc * u)) - m.radius_m, 0.0)


def sphere_trace(world: World, origin: FloatArray, direction: FloatArray, max_range_m: float,
                 eps_m: float = 1e-5) -> float:
    """Range along the ray to the first surface (ground included), or max_range_m."""
    d = direction / np.linalg.norm(direction)
    t = 0.0
    ground_t = -origin[2] / d[2] if (world.ground and d[2] > 1e-12 and origin[2] < 0) else math.inf
    for _ in range(100000):
        if t >= min(max_range_m, ground_t):
            break
        step = world_clearance(world, origin + t * d)
        if step < eps_m:
            return t
        t += step
    return min(max_range_m, ground_t)
