/* SPDX-License-Identifier: BSD-3-Clause */
/*
 * Translational quadrotor dynamics with first-order attitude and rotor lags.
 *
 * Why not a full rigid body: PX4's attitude and rate loops are stiff and fast
 * compared with the position loop, and the Gazebo Iris follows a tilt command
 * roughly like a first-order lag of tau ~ 1/MC_ROLL_P with the 220 deg/s rate
 * limit. Modelling the body z axis directly keeps the state small (11 numbers)
 * and makes the step cheap enough for Monte-Carlo campaigns.
 *
 * State x: pos NED (3), vel NED (3), body z axis NED (3, unit), yaw, rotor speed.
 */
#include <math.h>
#include "bf_sim_internal.h"

#define PI_D 3.14159265358979323846

static double wrap_pi(double a)
{
    while (a > PI_D) {
        a -= 2.0 * PI_D;
    }
    while (a < -PI_D) {
        a += 2.0 * PI_D;
    }
    return a;
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* Rotate b towards b_sp along the great circle: the rate is the angle error
 * over tau, capped at the rate limit (a first-order lag with saturation). */
static void body_z_rate(const bf_sim_vehicle_t *v, const double b[3], const double b_sp[3],
                        double db[3])
{
    double c = clampd(b[0] * b_sp[0] + b[1] * b_sp[1] + b[2] * b_sp[2], -1.0, 1.0);
    double t[3] = {b_sp[0] - c * b[0], b_sp[1] - c * b[1], b_sp[2] - c * b[2]};
    double st = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    db[0] = db[1] = db[2] = 0.0;
    if (st < 1e-12) {
        return;
    }
    double ang = atan2(st, c);
    double rate = ang / (double)v->tilt_tau_s;
    if (rate > (double)v->tilt_rate_max_rad_s) {
        rate = (double)v->tilt_rate_max_rad_s;
    }
    for (int i = 0; i < 3; i++) {
        db[i] = rate * t[i] / st;
    }
}

void bf_sim_plant_rhs(const bf_sim_vehicle_t *v, const bf_sim_cmd_t *c, const double wind_ned[3],
                      const double x[11], double dx[11])
{
    const double *vel = &x[3];
    const double *b = &x[6];
    double omega = x[10] > 0.0 ? x[10] : 0.0;
    double n = (double)v->n_rotors;
    double thrust_n = n * (double)v->motor_constant_n_s2 * omega * omega;
    double drag = n * omega * (double)v->rotor_drag_n_s_m_per_rad_s;
    double vr[3] = {vel[0] - wind_ned[0], vel[1] - wind_ned[1], vel[2] - wind_ned[2]};
    double vb = vr[0] * b[0] + vr[1] * b[1] + vr[2] * b[2];
    double m = (double)v->mass_kg;
    for (int i = 0; i < 3; i++) {
        dx[i] = vel[i];
        /* rotor drag acts on the air-relative velocity perpendicular to the rotor axis */
        dx[3 + i] = (-thrust_n * b[i] - drag * (vr[i] - vb * b[i])) / m;
    }
    dx[5] += BF_SIM_GRAVITY_M_S2;
    body_z_rate(v, b, c->body_z_ned, &dx[6]);
    double yr = wrap_pi(c->yaw_rad - x[9]) / (double)v->yaw_tau_s + c->yaw_rate_rad_s;
    dx[9] = clampd(yr, -(double)v->yaw_rate_max_rad_s, (double)v->yaw_rate_max_rad_s);
    double tau = c->omega_rad_s >= x[10] ? (double)v->motor_tau_up_s : (double)v->motor_tau_down_s;
    dx[10] = (c->omega_rad_s - x[10]) / tau;
}

static void pack(const bf_sim_state_t *s, double x[11])
{
    for (int i = 0; i < 3; i++) {
        x[i] = s->pos_ned_m[i];
        x[3 + i] = s->vel_ned_m_s[i];
        x[6 + i] = s->body_z_ned[i];
    }
    x[9] = s->yaw_rad;
    x[10] = s->omega_rad_s;
}

void bf_sim_plant_step(const bf_sim_vehicle_t *v, const bf_sim_cmd_t *c, const double wind_ned[3],
                       double dt_s, bf_sim_state_t *s, double acc_out[3])
{
    double x[11], k1[11], k2[11], k3[11], k4[11], tmp[11];
    pack(s, x);
    bf_sim_plant_rhs(v, c, wind_ned, x, k1);
    for (int i = 0; i < 11; i++) {
        tmp[i] = x[i] + 0.5 * dt_s * k1[i];
    }
    bf_sim_plant_rhs(v, c, wind_ned, tmp, k2);
    for (int i = 0; i < 11; i++) {
        tmp[i] = x[i] + 0.5 * dt_s * k2[i];
    }
    bf_sim_plant_rhs(v, c, wind_ned, tmp, k3);
    for (int i = 0; i < 11; i++) {
        tmp[i] = x[i] + dt_s * k3[i];
    }
    bf_sim_plant_rhs(v, c, wind_ned, tmp, k4);
    for (int i = 0; i < 11; i++) {
        x[i] += dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    double nb = sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8]);
    for (int i = 0; i < 3; i++) {
        acc_out[i] = (x[3 + i] - s->vel_ned_m_s[i]) / dt_s;
        s->pos_ned_m[i] = x[i];
        s->vel_ned_m_s[i] = x[3 + i];
        s->body_z_ned[i] = x[6 + i] / nb; /* RK4 drifts off the unit sphere slightly */
    }
    s->yaw_rad = wrap_pi(x[9]);
    s->omega_rad_s = x[10];
}

int32_t bf_sim_vehicle_check(const bf_sim_vehicle_t *v)
{
    int ok = isfinite(v->mass_kg) && v->mass_kg > 0.0f && v->n_rotors >= 1 && v->n_rotors <= 8 &&
             isfinite(v->motor_constant_n_s2) && v->motor_constant_n_s2 > 0.0f &&
             isfinite(v->omega_max_rad_s) && isfinite(v->omega_idle_rad_s) &&
             v->omega_idle_rad_s >= 0.0f && v->omega_max_rad_s > v->omega_idle_rad_s &&
             v->motor_tau_up_s > 0.0f && v->motor_tau_down_s > 0.0f &&
             isfinite(v->motor_tau_up_s) && isfinite(v->motor_tau_down_s) &&
             isfinite(v->rotor_drag_n_s_m_per_rad_s) && v->rotor_drag_n_s_m_per_rad_s >= 0.0f &&
             isfinite(v->tilt_tau_s) && v->tilt_tau_s > 0.0f &&
             isfinite(v->tilt_rate_max_rad_s) && v->tilt_rate_max_rad_s > 0.0f &&
             isfinite(v->yaw_tau_s) && v->yaw_tau_s > 0.0f &&
             isfinite(v->yaw_rate_max_rad_s) && v->yaw_rate_max_rad_s > 0.0f &&
             isfinite(v->radius_m) && v->radius_m >= 0.0f;
    return ok ? BF_SIM_OK : BF_SIM_ERR_VEHICLE;
}

void bf_sim_attitude_matrix(const double body_z_ned[3], double yaw_rad, double r[9])
{
    /* PX4 ControlMath::bodyzToAttitude: x axis from the yaw heading projected
     * onto the plane normal to body z; r is row-major, columns = body axes. */
    const double *z = body_z_ned;
    double yc[3] = {-sin(yaw_rad), cos(yaw_rad), 0.0};
    double bx[3] = {yc[1] * z[2] - yc[2] * z[1], yc[2] * z[0] - yc[0] * z[2],
                    yc[0] * z[1] - yc[1] * z[0]};
    double nx = sqrt(bx[0] * bx[0] + bx[1] * bx[1] + bx[2] * bx[2]);
    if (nx < 1e-9) {
        bx[0] = 1.0;
        bx[1] = bx[2] = 0.0;
        nx = 1.0;
    }
    for (int i = 0; i < 3; i++) {
        bx[i] /= nx;
    }
    double by[3] = {z[1] * bx[2] - z[2] * bx[1], z[2] * bx[0] - z[0] * bx[2],
                    z[0] * bx[1] - z[1] * bx[0]};
    for (int i = 0; i < 3; i++) {
        r[3 * i + 0] = bx[i];
        r[3 * i + 1] = by[i];
        r[3 * i + 2] = z[i];
    }
}

void bf_sim_roll_pitch(const double body_z_ned[3], double yaw_rad, double *roll_out,
                       double *pitch_out)
{
    double r[9];
    bf_sim_attitude_matrix(body_z_ned, yaw_rad, r);
    *pitch_out = asin(clampd(-r[6], -1.0, 1.0));
    *roll_out = atan2(r[7], r[8]);
}
