/* SPDX-License-Identifier: BSD-3-Clause */
/* Ray casting and clearance against boxes, vertical cylinders, thin members and the ground. */
#include <math.h>
#include "bf_sim_internal.h"

#define EPS 1e-12

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Slab test in the box frame (x along yaw heading, y 90 deg clockwise, z down). */
static int ray_box(const bf_sim_box_t *bx, const double o[3], const double d[3], double *t_out)
{
    double c = cos((double)bx->yaw_rad), s = sin((double)bx->yaw_rad);
    double rel[3] = {o[0] - bx->center_ned_m[0], o[1] - bx->center_ned_m[1],
                     o[2] - bx->center_ned_m[2]};
    double lo[3] = {c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1], rel[2]};
    double ld[3] = {c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]};
    double tmin = 0.0, tmax = INFINITY;
    for (int i = 0; i < 3; i++) {
        double h = (double)bx->half_extent_m[i];
        if (fabs(ld[i]) < EPS) {
            if (lo[i] < -h || lo[i] > h) {
                return 0;
            }
            continue;
        }
        double t1 = (-h - lo[i]) / ld[i], t2 = (h - lo[i]) / ld[i];
        if (t1 > t2) {
            double tmp = t1;
            t1 = t2;
            t2 = tmp;
        }
        tmin = t1 > tmin ? t1 : tmin;
        tmax = t2 < tmax ? t2 : tmax;
        if (tmin > tmax) {
            return 0;
        }
    }
    *t_out = tmin;
    return 1;
}

/* Finite vertical cylinder: side wall plus top and bottom discs. */
static int ray_cylinder(const bf_sim_cylinder_t *cy, const double o[3], const double d[3],
                        double *t_out)
{
    double r = (double)cy->radius_m;
    double z_bot = (double)cy->base_ned_m[2], z_top = z_bot - (double)cy->height_m;
    double px = o[0] - cy->base_ned_m[0], py = o[1] - cy->base_ned_m[1];
    double best = INFINITY;
    double a = d[0] * d[0] + d[1] * d[1];
    double c = px * px + py * py - r * r;
    if (c <= 0.0 && o[2] <= z_bot && o[2] >= z_top) {
        *t_out = 0.0; /* origin inside */
        return 1;
    }
    if (a > EPS) {
        double b = 2.0 * (px * d[0] + py * d[1]);
        double disc = b * b - 4.0 * a * c;
        if (disc >= 0.0) {
            double t = (-b - sqrt(disc)) / (2.0 * a);
            double z = o[2] + t * d[2];
            if (t >= 0.0 && z <= z_bot && z >= z_top) {
                best = t;
            }
        }
    }
    if (fabs(d[2]) > EPS) {
        const double zs[2] = {z_top, z_bot};
        for (int k = 0; k < 2; k++) {
            double t = (zs[k] - o[2]) / d[2];
            double x = px + t * d[0], y = py + t * d[1];
            if (t >= 0.0 && x * x + y * y <= r * r && t < best) {
                best = t;
            }
        }
    }
    if (isfinite(best)) {
        *t_out = best;
        return 1;
    }
    return 0;
}

/* Closest approach between the ray and the member's axis segment; a hit when it
 * is within the radius. Exact for a capsule up to the end caps, which is more
 * than enough for bars a few centimetres thick. */
static int ray_member(const bf_sim_member_t *mb, const double o[3], const double d[3],
                      double *t_out)
{
    double a[3] = {mb->a_ned_m[0], mb->a_ned_m[1], mb->a_ned_m[2]};
    double u[3] = {mb->b_ned_m[0] - a[0], mb->b_ned_m[1] - a[1], mb->b_ned_m[2] - a[2]};
    double len2 = dot3(u, u);
    double w[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    double r = (double)mb->radius_m;
    double dd = dot3(d, d), du = dot3(d, u), dw = dot3(d, w), uw = dot3(u, w);
    /* ray-vs-infinite-cylinder around the axis: |(w + t d) x u|^2 = r^2 |u|^2 */
    double qa = dd * len2 - du * du;
    double qb = 2.0 * (dw * len2 - du * uw);
    double qc = dot3(w, w) * len2 - uw * uw - r * r * len2;
    if (qa < EPS * len2) {
        return 0; /* ray parallel to the bar: it only meets the cap, ignore */
    }
    double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) {
        return 0;
    }
    double sq = sqrt(disc);
    double ts[2] = {(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)};
    for (int k = 0; k < 2; k++) {
        double t = ts[k];
        if (t < 0.0) {
            continue;
        }
        double s = (uw + t * du) / len2; /* position along the axis, 0..1 inside the bar */
        if (s >= 0.0 && s <= 1.0) {
            *t_out = t;
            return 1;
        }
    }
    return 0;
}

int32_t bf_sim_world_raycast(const bf_sim_world_t *w, const double o[3], const double d[3],
                             double max_range_m, double *range_out)
{
    double best = max_range_m;
    int hit = 0;
    double t;
    for (int32_t i = 0; i < w->n_boxes; i++) {
        if (ray_box(&w->boxes[i], o, d, &t) && t < best) {
            best = t;
            hit = 1;
        }
    }
    for (int32_t i = 0; i < w->n_cylinders; i++) {
        if (ray_cylinder(&w->cylinders[i], o, d, &t) && t < best) {
            best = t;
            hit = 1;
        }
    }
    for (int32_t i = 0; i < w->n_members; i++) {
        if (ray_member(&w->members[i], o, d, &t) && t < best) {
            best = t;
            hit = 1;
        }
    }
    if (w->ground && d[2] > EPS && o[2] < 0.0) {
        t = -o[2] / d[2];
        if (t < best) {
            best = t;
            hit = 1;
        }
    }
    *range_out = best;
    return hit;
}

static double dist_box(const bf_sim_box_t *bx, const double p[3])
{
    double c = cos((double)bx->yaw_rad), s = sin((double)bx->yaw_rad);
    double rel[3] = {p[0] - bx->center_ned_m[0], p[1] - bx->center_ned_m[1],
                     p[2] - bx->center_ned_m[2]};
    double l[3] = {c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1], rel[2]};
    double acc = 0.0;
    for (int i = 0; i < 3; i++) {
        double e = fabs(l[i]) - (double)bx->half_extent_m[i];
        if (e > 0.0) {
            acc += e * e;
        }
    }
    return sqrt(acc);
}

static double dist_cylinder(const bf_sim_cylinder_t *cy, const double p[3])
{
    double dx = p[0] - cy->base_ned_m[0], dy = p[1] - cy->base_ned_m[1];
    double er = sqrt(dx * dx + dy * dy) - (double)cy->radius_m;
    double z_bot = (double)cy->base_ned_m[2], z_top = z_bot - (double)cy->height_m;
    double ez = p[2] > z_bot ? p[2] - z_bot : (p[2] < z_top ? z_top - p[2] : 0.0);
    er = er > 0.0 ? er : 0.0;
    return sqrt(er * er + ez * ez);
}

static double dist_member(const bf_sim_member_t *mb, const double p[3])
{
    double u[3] = {mb->b_ned_m[0] - mb->a_ned_m[0], mb->b_ned_m[1] - mb->a_ned_m[1],
                   mb->b_ned_m[2] - mb->a_ned_m[2]};
    double w[3] = {p[0] - mb->a_ned_m[0], p[1] - mb->a_ned_m[1], p[2] - mb->a_ned_m[2]};
    double s = dot3(u, w) / dot3(u, u);
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    double q[3] = {w[0] - s * u[0], w[1] - s * u[1], w[2] - s * u[2]};
    double dd = sqrt(dot3(q, q)) - (double)mb->radius_m;
    return dd > 0.0 ? dd : 0.0;
}

double bf_sim_world_clearance(const bf_sim_world_t *w, const double p[3])
{
    double best = INFINITY;
    for (int32_t i = 0; i < w->n_boxes; i++) {
        double d = dist_box(&w->boxes[i], p);
        best = d < best ? d : best;
    }
    for (int32_t i = 0; i < w->n_cylinders; i++) {
        double d = dist_cylinder(&w->cylinders[i], p);
        best = d < best ? d : best;
    }
    for (int32_t i = 0; i < w->n_members; i++) {
        double d = dist_member(&w->members[i], p);
        best = d < best ? d : best;
    }
    return best;
}

int32_t bf_sim_world_check(const bf_sim_world_t *w)
{
    if (w == NULL || w->n_boxes < 0 || w->n_cylinders < 0 || w->n_members < 0 ||
        (w->n_boxes > 0 && w->boxes == NULL) || (w->n_cylinders > 0 && w->cylinders == NULL) ||
        (w->n_members > 0 && w->members == NULL)) {
        return BF_SIM_ERR_WORLD;
    }
    for (int32_t i = 0; i < w->n_boxes; i++) {
        const bf_sim_box_t *b = &w->boxes[i];
        for (int k = 0; k < 3; k++) {
            if (!isfinite(b->center_ned_m[k]) || !(b->half_extent_m[k] > 0.0f) ||
                !isfinite(b->half_extent_m[k])) {
                return BF_SIM_ERR_WORLD;
            }
        }
        if (!isfinite(b->yaw_rad)) {
            return BF_SIM_ERR_WORLD;
        }
    }
    for (int32_t i = 0; i < w->n_cylinders; i++) {
        const bf_sim_cylinder_t *c = &w->cylinders[i];
        if (!isfinite(c->base_ned_m[0]) || !isfinite(c->base_ned_m[1]) ||
            !isfinite(c->base_ned_m[2]) || !(c->radius_m > 0.0f) || !(c->height_m > 0.0f) ||
            !isfinite(c->radius_m) || !isfinite(c->height_m)) {
            return BF_SIM_ERR_WORLD;
        }
    }
    for (int32_t i = 0; i < w->n_members; i++) {
        const bf_sim_member_t *m = &w->members[i];
        double l2 = 0.0;
        for (int k = 0; k < 3; k++) {
            if (!isfinite(m->a_ned_m[k]) || !isfinite(m->b_ned_m[k])) {
                return BF_SIM_ERR_WORLD;
            }
            double dk = (double)m->b_ned_m[k] - (double)m->a_ned_m[k];
            l2 += dk * dk;
        }
        if (!(l2 > 1e-8) || !(m->radius_m > 0.0f) || !isfinite(m->radius_m)) {
            return BF_SIM_ERR_WORLD;
        }
    }
    return BF_SIM_OK;
}
