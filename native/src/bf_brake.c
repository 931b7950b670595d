/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_brake.h"
#include "bambi/bf_math.h"
#if defined(__SSE2__) && !(defined(__ARM_ARCH) && !defined(__ARM_NEON)) && !defined(BF_NO_SIMD)
#include <emmintrin.h>
#define BF_BRAKE_SSE2 1
#else
#define BF_BRAKE_SSE2 0
#endif

#define BF_BRAKE_G_M_S2 9.80665f

float bf_brake_accel_m_s2(float tan_tilt_max, float thr_max, float hover_thrust, float frac)
{
    const float room = thr_max * thr_max - hover_thrust * hover_thrust;
    const float by_thrust = room > 0.0f ? bf_math_sqrt(room) / hover_thrust : 0.0f;
    const float ratio = tan_tilt_max < by_thrust ? tan_tilt_max : by_thrust;
    return frac * BF_BRAKE_G_M_S2 * ratio;
}

void bf_brake_params_init(bf_brake_params_t *p, float d_keep_m, float delay_s, float gamma_per_s,
                          float gamma_clear_per_s, float accel_m_s2, float hover_thrust)
{
    p->d_keep_m = d_keep_m;
    p->delay_s = delay_s;
    p->gamma_per_s = gamma_per_s;
    p->gamma_clear_per_s = gamma_clear_per_s;
    p->accel_m_s2 = accel_m_s2;
    p->thrust_per_accel = hover_thrust / BF_BRAKE_G_M_S2;
}

/* Per-cycle constants of the bound, so that each element costs a handful of operations:
 *   v+    = max(v_j, 0)
 *   h_j   = e_j - v+ (tau + v+ / (2 a))
 *   num_j = k (gamma_j h_j - v_j)
 *   A_j   = num_j / (tau + v+ / a)            if num_j >= 0
 *         = num_j / tau0                      otherwise */
typedef struct {
    float kg_obstacle;  /**< k gamma_per_s */
    float kg_clear;     /**< k gamma_clear_per_s */
    float e_clear;      /**< elements at or above: "no obstacle" */
    float k;            /**< thrust per acceleration */
    float tau;          /**< delay + scan age, s */
    float tau0;         /**< max(delay, BF_BRAKE_MIN_TAU0_S), s */
    float inv_a;        /**< 1 / a_brake */
    float half_inv_a;   /**< 1 / (2 a_brake) */
} bf_brake_cycle_t;

static void bf_brake_cycle_init(const bf_brake_params_t *p, float e_clear, float tau_s,
                                bf_brake_cycle_t *c)
{
    c->k = p->thrust_per_accel;
    c->kg_obstacle = p->thrust_per_accel * p->gamma_per_s;
    c->kg_clear = p->thrust_per_accel * p->gamma_clear_per_s;
    c->e_clear = e_clear;
    c->tau = tau_s;
    c->tau0 = BF_BRAKE_MIN_TAU0_S;
    c->inv_a = 1.0f / p->accel_m_s2;
    c->half_inv_a = 0.5f * c->inv_a;
}

/* Stopping margin h of an element at e = d - d_keep with closing speed v (<= 0: e). */
static inline float bf_brake_margin(const bf_brake_cycle_t *c, float e, float v)
{
    const float vp = v > 0.0f ? v : 0.0f;
    return e - vp * (c->tau + vp * c->half_inv_a);
}

/* The element's bound A_j for closing speed v (negative: receding). */
static inline float bf_brake_bound(const bf_brake_cycle_t *c, float e, float v)
{
    const float kg = e >= c->e_clear ? c->kg_clear : c->kg_obstacle;
    const float num = kg * bf_brake_margin(c, e, v) - c->k * v;
    const float vp = v > 0.0f ? v : 0.0f;
    return num >= 0.0f ? num / (c->tau + vp * c->inv_a) : num / c->tau0;
}

/* Pass 1: bounds of every element into a[], and the most violated one at thrust t
 * (lowest index on ties). Returns its index or -1; *viol_out its violation. */
__attribute__((unused))
static int32_t bf_brake_pass_bounds_scalar(const bf_brake_cycle_t *c, const float *e, const float *dx,
                                    const float *dy, const float vel[2], const float t[2],
                                    float *a, float *viol_out)
{
    int32_t best = -1;
    float best_viol = 0.0f;
    for (int32_t j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        const float v = vel[0] * dx[j] + vel[1] * dy[j];
        a[j] = bf_brake_bound(c, e[j], v);
        const float viol = (t[0] * dx[j] + t[1] * dy[j]) - a[j];
        if (viol > best_viol) {
            best_viol = viol;
            best = j;
        }
    }
    *viol_out = best_viol;
    return best;
}

#if BF_BRAKE_SSE2
/* Lanes of an arg-extreme search: value and index per lane; the reduction picks the
 * extreme value and, among equal values, the lowest index (the scalar loop's first hit). */
static int32_t bf_brake_reduce(const float v4[4], const int32_t i4[4], int want_max,
                               float *v_out)
{
    int32_t best = i4[0];
    float bv = v4[0];
    for (int k = 1; k < 4; ++k) {
        const int better = want_max ? v4[k] > bv : v4[k] < bv;
        const int tie = !(v4[k] > bv) && !(v4[k] < bv);
        if (better || (tie && i4[k] >= 0 && (best < 0 || i4[k] < best))) {
            bv = v4[k];
            best = i4[k];
        }
    }
    *v_out = bv;
    return best;
}

static __m128 bf_sel(__m128 mask, __m128 a, __m128 b)
{
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

static __m128i bf_seli(__m128 mask, __m128i a, __m128i b)
{
    const __m128i m = _mm_castps_si128(mask);
    return _mm_or_si128(_mm_and_si128(m, a), _mm_andnot_si128(m, b));
}

/* Pass 1, four elements per step: the same operations in the same order as the scalar
 * bound, so the same bits. */
static int32_t bf_brake_pass_bounds(const bf_brake_cycle_t *c, const float *e, const float *dx,
                                    const float *dy, const float vel[2], const float t[2],
                                    float *a, float *viol_out)
{
    const __m128 zero = _mm_setzero_ps();
    const __m128 vx = _mm_set1_ps(vel[0]), vy = _mm_set1_ps(vel[1]);
    const __m128 tx = _mm_set1_ps(t[0]), ty = _mm_set1_ps(t[1]);
    const __m128 tau = _mm_set1_ps(c->tau), tau0 = _mm_set1_ps(c->tau0);
    const __m128 inv_a = _mm_set1_ps(c->inv_a), half_inv_a = _mm_set1_ps(c->half_inv_a);
    const __m128 kg_o = _mm_set1_ps(c->kg_obstacle), kg_c = _mm_set1_ps(c->kg_clear);
    const __m128 e_clear = _mm_set1_ps(c->e_clear), k = _mm_set1_ps(c->k);
    __m128 best = zero;
    __m128i best_i = _mm_set1_epi32(-1);
    __m128i idx = _mm_setr_epi32(0, 1, 2, 3);
    const __m128i four = _mm_set1_epi32(4);
    for (int32_t j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        const __m128 cx = _mm_loadu_ps(&dx[j]), cy = _mm_loadu_ps(&dy[j]);
        const __m128 ej = _mm_loadu_ps(&e[j]);
        const __m128 v = _mm_add_ps(_mm_mul_ps(vx, cx), _mm_mul_ps(vy, cy));
        const __m128 vp = _mm_max_ps(v, zero);
        const __m128 h = _mm_sub_ps(ej, _mm_mul_ps(vp, _mm_add_ps(tau, _mm_mul_ps(vp, half_inv_a))));
        const __m128 kg = bf_sel(_mm_cmpge_ps(ej, e_clear), kg_c, kg_o);
        const __m128 num = _mm_sub_ps(_mm_mul_ps(kg, h), _mm_mul_ps(k, v));
        const __m128 den = bf_sel(_mm_cmpge_ps(num, zero), _mm_add_ps(tau, _mm_mul_ps(vp, inv_a)), tau0);
        const __m128 aj = _mm_div_ps(num, den);
        _mm_storeu_ps(&a[j], aj);
        const __m128 viol = _mm_sub_ps(_mm_add_ps(_mm_mul_ps(tx, cx), _mm_mul_ps(ty, cy)), aj);
        const __m128 up = _mm_cmpgt_ps(viol, best);
        best = bf_sel(up, viol, best);
        best_i = bf_seli(up, idx, best_i);
        idx = _mm_add_epi32(idx, four);
    }
    float b4[4];
    int32_t i4[4];
    _mm_storeu_ps(b4, best);
    _mm_storeu_si128((__m128i *)(void *)i4, best_i);
    return bf_brake_reduce(b4, i4, 1, viol_out);
}
#else
#define bf_brake_pass_bounds bf_brake_pass_bounds_scalar
#endif

/* Pass 2: the interval [lo, hi] of steps s along the line of j1 (T = t1 + s t, t the
 * line direction) that every other bound leaves: T . u_j <= a_j gives s (t . u_j) <=
 * a_j - t1 . u_j. Returns the index of the bound that sets the chosen end, or -1. */
typedef struct {
    float lo, hi;
    float c_lo, c_hi;    /**< |t . u| of the bounds that set lo and hi (rounding of the step) */
    int32_t j_lo, j_hi;
    int32_t j_par;       /**< most violated bound parallel to u_j1 (no step can meet it), or -1 */
    float slack_par;     /**< its slack (< 0) */
} bf_brake_interval_t;

__attribute__((unused))
static void bf_brake_pass_line_scalar(const float *dx, const float *dy, const float *a, int32_t j1,
                               const float t1[2], const float t[2], float tol,
                               bf_brake_interval_t *iv)
{
    iv->lo = -BF_BRAKE_NO_BOUND;
    iv->hi = BF_BRAKE_NO_BOUND;
    iv->c_lo = iv->c_hi = 1.0f;
    iv->j_lo = iv->j_hi = -1;
    iv->j_par = -1;
    iv->slack_par = -tol;
    for (int32_t j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        if (j == j1 || !(a[j] < BF_BRAKE_NO_BOUND)) {
            continue;
        }
        const float c = t[0] * dx[j] + t[1] * dy[j];
        const float slack = a[j] - (t1[0] * dx[j] + t1[1] * dy[j]);
        if (c > BF_BRAKE_PARALLEL_SIN) {
            const float s = slack / c;
            if (s < iv->hi) {
                iv->hi = s;
                iv->c_hi = c;
                iv->j_hi = j;
            }
        } else if (c < -BF_BRAKE_PARALLEL_SIN) {
            const float s = slack / c;
            if (s > iv->lo) {
                iv->lo = s;
                iv->c_lo = -c;
                iv->j_lo = j;
            }
        } else if (slack < iv->slack_par) {
            iv->slack_par = slack;
            iv->j_par = j;
        }
    }
}

#if BF_BRAKE_SSE2
static void bf_brake_pass_line(const float *dx, const float *dy, const float *a, int32_t j1,
                               const float t1[2], const float t[2], float tol,
                               bf_brake_interval_t *iv)
{
    const __m128 par = _mm_set1_ps(BF_BRAKE_PARALLEL_SIN), npar = _mm_set1_ps(-BF_BRAKE_PARALLEL_SIN);
    const __m128 no_bound = _mm_set1_ps(BF_BRAKE_NO_BOUND);
    const __m128 lx = _mm_set1_ps(t[0]), ly = _mm_set1_ps(t[1]);
    const __m128 px = _mm_set1_ps(t1[0]), py = _mm_set1_ps(t1[1]);
    const __m128i skip = _mm_set1_epi32(j1), four = _mm_set1_epi32(4);
    __m128i idx = _mm_setr_epi32(0, 1, 2, 3);
    __m128 hi = no_bound, lo = _mm_set1_ps(-BF_BRAKE_NO_BOUND), sp = _mm_set1_ps(-tol);
    __m128 c_hi = _mm_set1_ps(1.0f), c_lo = _mm_set1_ps(1.0f);
    __m128i j_hi = _mm_set1_epi32(-1), j_lo = _mm_set1_epi32(-1), j_par = _mm_set1_epi32(-1);
    for (int32_t j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        const __m128 cx = _mm_loadu_ps(&dx[j]), cy = _mm_loadu_ps(&dy[j]);
        const __m128 aj = _mm_loadu_ps(&a[j]);
        const __m128 use = _mm_andnot_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(idx, skip)),
                                         _mm_cmplt_ps(aj, no_bound));
        const __m128 c = _mm_add_ps(_mm_mul_ps(lx, cx), _mm_mul_ps(ly, cy));
        const __m128 slack = _mm_sub_ps(aj, _mm_add_ps(_mm_mul_ps(px, cx), _mm_mul_ps(py, cy)));
        const __m128 up = _mm_cmpgt_ps(c, par), down = _mm_cmplt_ps(c, npar);
        const __m128 s = _mm_div_ps(slack, c);
        const __m128 m_hi = _mm_and_ps(_mm_and_ps(use, up), _mm_cmplt_ps(s, hi));
        hi = bf_sel(m_hi, s, hi);
        c_hi = bf_sel(m_hi, c, c_hi);
        j_hi = bf_seli(m_hi, idx, j_hi);
        const __m128 m_lo = _mm_and_ps(_mm_and_ps(use, down), _mm_cmpgt_ps(s, lo));
        lo = bf_sel(m_lo, s, lo);
        c_lo = bf_sel(m_lo, _mm_sub_ps(_mm_setzero_ps(), c), c_lo);
        j_lo = bf_seli(m_lo, idx, j_lo);
        const __m128 side = _mm_or_ps(up, down);
        const __m128 m_par = _mm_and_ps(_mm_andnot_ps(side, use), _mm_cmplt_ps(slack, sp));
        sp = bf_sel(m_par, slack, sp);
        j_par = bf_seli(m_par, idx, j_par);
        idx = _mm_add_epi32(idx, four);
    }
    float v4[4], c4[4];
    int32_t i4[4];
    _mm_storeu_ps(v4, hi);
    _mm_storeu_si128((__m128i *)(void *)i4, j_hi);
    iv->j_hi = bf_brake_reduce(v4, i4, 0, &iv->hi);
    _mm_storeu_ps(c4, c_hi);
    iv->c_hi = 1.0f;
    for (int k = 0; k < 4; ++k) {
        if (i4[k] == iv->j_hi && iv->j_hi >= 0) {
            iv->c_hi = c4[k];
        }
    }
    _mm_storeu_ps(v4, lo);
    _mm_storeu_si128((__m128i *)(void *)i4, j_lo);
    iv->j_lo = bf_brake_reduce(v4, i4, 1, &iv->lo);
    _mm_storeu_ps(c4, c_lo);
    iv->c_lo = 1.0f;
    for (int k = 0; k < 4; ++k) {
        if (i4[k] == iv->j_lo && iv->j_lo >= 0) {
            iv->c_lo = c4[k];
        }
    }
    _mm_storeu_ps(v4, sp);
    _mm_storeu_si128((__m128i *)(void *)i4, j_par);
    iv->j_par = bf_brake_reduce(v4, i4, 0, &iv->slack_par);
}
#else
#define bf_brake_pass_line bf_brake_pass_line_scalar
#endif

/* The least-norm point of the bounds with j on its line: project t0 onto j's line, then
 * step along it into the interval the other bounds leave. Writes the point, the other
 * active bound (or -1) and whether the bounds could not all be met. */
static void bf_brake_on_line(const float *dx, const float *dy, const float *a, int32_t j,
                             const float t0[2], float tol, float t_out[2], int32_t *j_other,
                             int32_t *j_next, int32_t *infeasible)
{
    const float ux = dx[j], uy = dy[j];
    const float viol = (t0[0] * ux + t0[1] * uy) - a[j];
    const float t1[2] = {t0[0] - viol * ux, t0[1] - viol * uy};
    const float line[2] = {-uy, ux};
    bf_brake_interval_t iv;
    bf_brake_pass_line(dx, dy, a, j, t1, line, tol, &iv);
    t_out[0] = t1[0];
    t_out[1] = t1[1];
    *j_other = -1;
    *j_next = -1;
    *infeasible = 0;
    if (iv.j_par >= 0) {
        /* a bound (anti)parallel to j's is still violated: the same direction is met by
         * going further along it, the opposite one cannot be met with j: halfway */
        const float px = dx[iv.j_par], py = dy[iv.j_par];
        const int same = px * ux + py * uy > 0.0f;
        const float k = same ? iv.slack_par : 0.5f * iv.slack_par;
        t_out[0] += k * px;
        t_out[1] += k * py;
        *j_other = iv.j_par;
        *infeasible = !same;
        return;
    }
    float step = 0.0f;
    /* a slack's rounding becomes tol / c in steps: several bounds meeting in one point
     * (lo = hi) must not make the line look empty */
    if (iv.lo > iv.hi + tol / iv.c_lo + tol / iv.c_hi) {
        /* no point of the line meets every bound: halfway between the tightest ones; the
         * more violated of those two is the next line to try */
        *infeasible = 1;
        step = 0.5f * (iv.lo + iv.hi);
        const float v_lo = (t0[0] * dx[iv.j_lo] + t0[1] * dy[iv.j_lo]) - a[iv.j_lo];
        const float v_hi = (t0[0] * dx[iv.j_hi] + t0[1] * dy[iv.j_hi]) - a[iv.j_hi];
        *j_next = v_lo > v_hi ? iv.j_lo : iv.j_hi;
    } else if (iv.hi < 0.0f) {
        step = iv.hi;
        *j_other = iv.j_hi;
    } else if (iv.lo > 0.0f) {
        step = iv.lo;
        *j_other = iv.j_lo;
    }
    t_out[0] += step * line[0];
    t_out[1] += step * line[1];
}

/* KKT check of a two-bound solution t: t0 - t = l1 u1 + l2 u2 must have l1 >= 0. Returns
 * 1 if j1's multiplier is negative (j1 should not be active). */
static int bf_brake_drop_first(const float *dx, const float *dy, int32_t j1, int32_t j2,
                               const float t0[2], const float t[2])
{
    const float ex = t0[0] - t[0], ey = t0[1] - t[1];
    const float det = dx[j1] * dy[j2] - dy[j1] * dx[j2];
    if (!(det > BF_BRAKE_PARALLEL_SIN) && !(det < -BF_BRAKE_PARALLEL_SIN)) {
        return 0;
    }
    const float l1 = (ex * dy[j2] - ey * dx[j2]) / det;
    return l1 < 0.0f;
}

int32_t bf_brake_solve(const bf_brake_params_t *p, const float *e, float e_clear,
                       const float *dir_x, const float *dir_y, const float vel[2],
                       const float thrust[2], float tau_s, bf_brake_result_t *out)
{
    bf_brake_cycle_t c;
    bf_brake_cycle_init(p, e_clear, tau_s, &c);
    float a[BF_OBSTACLE_MAX_ELEMENTS];
    float viol1;
    const int32_t j_first = bf_brake_pass_bounds(&c, e, dir_x, dir_y, vel, thrust, a, &viol1);
    out->correction[0] = out->correction[1] = 0.0f;
    out->bound[0] = out->bound[1] = 0.0f;
    out->active[0] = out->active[1] = -1;
    out->margin_m = 0.0f;
    out->infeasible = 0;
    if (j_first < 0) {
        return 0;
    }
    const float tol = BF_BRAKE_SLACK_TOL *
                      (1.0f + (thrust[0] < 0.0f ? -thrust[0] : thrust[0]) +
                       (thrust[1] < 0.0f ? -thrust[1] : thrust[1]) + (viol1 < 0.0f ? -viol1 : viol1));
    /* Active set in 2D: start with the most violated bound on its line; if the second bound
     * met on that line shows the first should not be active (negative multiplier), go on
     * with the second. At most BF_BRAKE_MAX_SWITCHES lines are tried. */
    int32_t j1 = j_first, j2 = -1, j_next = -1, infeasible = 0;
    float t[2];
    /* the last line point that met every bound, kept for when the search ends on an empty line */
    int32_t f1 = -1, f2 = -1;
    float tf[2] = {0.0f, 0.0f};
    for (int k = 0; k < BF_BRAKE_MAX_SWITCHES; ++k) {
        bf_brake_on_line(dir_x, dir_y, a, j1, thrust, tol, t, &j2, &j_next, &infeasible);
        if (!infeasible) {
            f1 = j1;
            f2 = j2;
            tf[0] = t[0];
            tf[1] = t[1];
        }
        /* a line without a point meeting every bound, or a negative multiplier: j1 is not
         * active at the optimum; go on with the line the search points to */
        if (k + 1 == BF_BRAKE_MAX_SWITCHES) {
            break;
        }
        if (j_next >= 0) {
            j1 = j_next;
        } else if (!infeasible && j2 >= 0 && bf_brake_drop_first(dir_x, dir_y, j1, j2, thrust, t)) {
            j1 = j2;
        } else {
            break;
        }
    }
    if (infeasible && f1 >= 0) {
        infeasible = 0;
        j1 = f1;
        j2 = f2;
        t[0] = tf[0];
        t[1] = tf[1];
    }
    out->infeasible = infeasible;
    out->active[0] = j1;
    out->active[1] = j2;
    out->bound[0] = a[j1];
    out->bound[1] = j2 >= 0 ? a[j2] : 0.0f;
    out->correction[0] = t[0] - thrust[0];
    out->correction[1] = t[1] - thrust[1];
    const float v1 = vel[0] * dir_x[j1] + vel[1] * dir_y[j1];
    out->margin_m = bf_brake_margin(&c, e[j1], v1);
    return 1;
}

int32_t bf_brake_cannot_act(const bf_brake_params_t *p, float e_min, float e_clear,
                            int32_t include_clear, const float vel[2], const float thrust[2],
                            float tau_s)
{
    bf_brake_cycle_t c;
    bf_brake_cycle_init(p, e_clear, tau_s, &c);
    const float speed = bf_math_sqrt(vel[0] * vel[0] + vel[1] * vel[1]);
    float lowest = bf_brake_bound(&c, e_min, speed);
    if (include_clear) {
        const float clear = bf_brake_bound(&c, e_clear, speed);
        lowest = clear < lowest ? clear : lowest;
    }
    /* |T . u_j| <= |T| |u_j| and the table's |u_j| is 1 within a few ulp */
    const float t_norm = bf_math_sqrt(thrust[0] * thrust[0] + thrust[1] * thrust[1]);
    return t_norm * 1.00001f <= lowest;
}

void bf_brake_hold_reset(bf_brake_hold_t *h, const float rot[2])
{
    /* seen_us is read only where e_m holds a reading; leaving it alone keeps this (called
     * from ingest) free of the memset a zeroing loop compiles to */
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        h->e_m[j] = BF_BRAKE_FAR;
    }
    h->rot[0] = rot[0];
    h->rot[1] = rot[1];
    h->used = 0;
}

void bf_brake_hold_check_turn(bf_brake_hold_t *h, const float rot[2])
{
    /* cos of the turn: the dot product of the two unit rotations */
    const float c = h->rot[0] * rot[0] + h->rot[1] * rot[1];
    if (c < BF_BRAKE_HOLD_MIN_COS) {
        bf_brake_hold_reset(h, rot);
    }
}

/* The held reading of element j counted down to now, or BF_BRAKE_FAR once it has expired
 * (older than hold_us, or more than travel_max_m flown across the element since, at the
 * current velocity: c_lateral = v x u_j). */
static float bf_brake_held(const bf_brake_hold_t *h, int j, float c_closing, float c_lateral,
                           uint64_t now_us, uint32_t hold_us, float travel_max_m, float d_keep_m)
{
    const uint64_t age_us = now_us - h->seen_us[j];
    if (age_us > (uint64_t)hold_us) {
        return BF_BRAKE_FAR;
    }
    /* within hold_us (<= 5 s) the age fits 32 bits: a conversion the Cortex-M FPU does in
     * one instruction (a 64-bit one would call __aeabi_ul2f) */
    const float age_s = (float)(uint32_t)age_us * 1.0e-6f;
    const float lateral = c_lateral < 0.0f ? -c_lateral : c_lateral;
    if (lateral * age_s > travel_max_m) {
        return BF_BRAKE_FAR;
    }
    const float held = h->e_m[j] - (c_closing > 0.0f ? c_closing : 0.0f) * age_s;
    return held > -d_keep_m ? held : -d_keep_m;
}

float bf_brake_hold_apply(bf_brake_hold_t *h, float *e, float e_clear, const float *dir_x,
                          const float *dir_y, const float vel[2], uint64_t now_us,
                          uint32_t hold_us, float travel_max_m, float d_keep_m)
{
    float lowest = BF_BRAKE_FAR;
    int32_t used = 0;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        if (e[j] < e_clear) {
            /* an obstacle reading, nearer or farther, is the element's hold from now on */
            h->e_m[j] = e[j];
            h->seen_us[j] = now_us;
            continue;
        }
        if (h->e_m[j] < BF_BRAKE_FAR) {
            const float c = vel[0] * dir_x[j] + vel[1] * dir_y[j];
            const float l = vel[0] * dir_y[j] - vel[1] * dir_x[j];
            const float held = bf_brake_held(h, j, c, l, now_us, hold_us, travel_max_m, d_keep_m);
            /* beyond this scan's range it would claim more than the sensor can see (and
             * count as a "no obstacle" reading there): dropped, as an expired one is */
            if (held < e_clear) {
                e[j] = held;
                lowest = held < lowest ? held : lowest;
                ++used;
            } else {
                h->e_m[j] = BF_BRAKE_FAR;
            }
        }
    }
    h->used = used;
    return lowest;
}
