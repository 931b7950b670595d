/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_brake.h
 * @brief The braking layer of the spec profile: a control-barrier condition per scan
 *        element that keeps the vehicle able to stop d_keep short of every obstacle,
 *        given the sensor and tracking delay and the deceleration the saturation allows.
 *
 * Per element j (unit vector u_j towards it, distance d_j; message frame):
 *   v_j = v . u_j                                          closing speed (< 0: receding), m/s
 *   tau = delay_s + age of the scan                        s
 *   h_j = d_j - d_keep - v+ tau - v+^2 / (2 a_brake)       stopping margin, m, v+ = max(v_j, 0)
 * Between two scans d_j is constant while the scan ages (d tau/dt = 1), so while closing
 *   dh_j/dt = -v_j - (tau + v_j / a_brake) a_j,   a_j = d v_j/dt (acceleration towards j).
 * The barrier condition dh_j/dt >= -gamma h_j bounds a_j from above (gamma is gamma_per_s
 * for obstacles and gamma_clear_per_s for "no obstacle" readings, which brake_unseen puts
 * at max_distance: the rate only shapes the approach to h = 0, so the sensor-range speed
 * limit can be approached briskly while real obstacles are approached with more margin;
 * at constant speed the condition keeps h >= v / gamma):
 *   a_max_j = (gamma h_j - v_j) / (tau + v+ / a_brake)   if gamma h_j >= v_j
 *   a_max_j = (gamma h_j - v_j) / tau0                   otherwise,
 * tau0 = BF_BRAKE_MIN_TAU0_S, the time constant of the response inside the margin. a_max_j is continuous and non-increasing in v_j
 * and in the scan age, and non-decreasing in d_j. Every element constrains, receding ones
 * too: inside d_keep (h < 0) the vehicle is pushed out unless it already recedes at gamma
 * |h|, and from rest next to an obstacle it may accelerate towards it only as far as the
 * barrier allows. Acceleration becomes normalised thrust through k = hover_thrust / g, so
 * the constraint on the thrust setpoint T is
 *   T . u_j <= A_j = k a_max_j.
 *
 * The layer changes T as little as possible (least-norm) to meet the constraints, by an
 * active-set search in 2D (at most two constraints are active at the solution). With a
 * constraint j1 active, the least-norm point lies on its line: T0 is projected onto the
 * line (T1), and then moved along it to the nearest point of the interval that every other
 * constraint leaves on the line (one pass: each bounds the step from one side); the one
 * that ends the step is the second active constraint j2. If the multiplier of j1 comes out
 * negative (T0 - T = l1 u1 + l2 u2 with l1 < 0), j1 is not active at the optimum and the
 * search goes on with j2's line; if the line has no point meeting every bound, it goes on
 * with the more violated of the two bounds that close it. It starts with the most violated
 * constraint and tries at most BF_BRAKE_MAX_SWITCHES lines; when a line's point is feasible
 * with both multipliers >= 0 the result is the exact least-norm solution.
 * When the constraints leave no point on the line (they cannot all hold: boxed in closer
 * than d_keep, or a corridor narrower than 2 d_keep while closing on both walls), the step
 * goes halfway between the two tightest bounds and the result is flagged infeasible.
 *
 * Saturation (bf_saturate_apply): scaling the result down, as listing 3.3 does, keeps every
 * bound A_j >= 0 satisfied but weakens a bound A_j < 0 (a push away); so when the solution
 * has one active bound and it is negative, the component along -u_j1 is kept and the rest
 * cut first. A vertex of two bounds is scaled as a whole (a symmetric pair stays symmetric).
 *
 * Braking acceleration (what listing 3.3's saturation leaves at hover thrust h):
 *   a_brake = brake_accel_frac * g * min(tan(tilt_max), sqrt(thr_max^2 - h^2) / h).
 */
#ifndef BAMBI_BF_BRAKE_H
#define BAMBI_BF_BRAKE_H

#include <stdint.h>
#include "bambi/bf_obstacle.h"

/** Stored q_j of an element that sets no constraint (unknown or ignored reading). */
#define BF_BRAKE_FAR 1.0e9f
/** Larger than any bound: the open ends of a line's interval. */
#define BF_BRAKE_NO_BOUND 1.0e30f
/** Constraints whose normal is within this |sin| of u_j1 cannot bound the step along the
 *  line of j1; they count as met when their slack is at least -BF_BRAKE_SLACK_TOL * scale. */
#define BF_BRAKE_PARALLEL_SIN 1.0e-3f
#define BF_BRAKE_SLACK_TOL 1.0e-5f
/** tau0, the time constant of the response where gamma h < v (inside the margin), s. */
#define BF_BRAKE_MIN_TAU0_S 0.15f
/** Lines of the active-set search (the most violated bound's, then the bounds that replace it). */
#define BF_BRAKE_MAX_SWITCHES 4

/** Hold: at most this turn of the message frame (body-frame scans: yaw) between the scan
 *  that saw a held reading and the current one; a larger turn drops every hold, rad. */
#define BF_BRAKE_HOLD_MAX_TURN_RAD 0.0436332313f /* 2.5 deg, half the finest 5 deg element */
/** cos(BF_BRAKE_HOLD_MAX_TURN_RAD) (what the test compares with). */
#define BF_BRAKE_HOLD_MIN_COS 0.999048222f

/**
 * The layer's memory of thin obstacles. A sparse scan (40 rays 9 deg apart, say) returns a
 * pole or a lattice member only while it lies on a ray: as the vehicle moves, a member seen
 * at 1 m one scan falls between two rays the next, and a layer that forgets it lets the
 * vehicle accelerate into it. So each element keeps its last obstacle reading, and where
 * the current scan returns no obstacle there (unknown or "no obstacle"), the held one
 * stands in for it, counted down by the closing speed:
 *   e_held(t) = max(e_seen - c_j (t - t_seen), -d_keep),   c_j = max(0, v . u_j),
 * with v the velocity of the last thrust call (0 before there is one) and u_j the element
 * direction. The count-down is exact along the element; what it cannot follow is the
 * reading moving off the element's ray as the vehicle flies across it, so a held reading is
 * only as good as the sideways distance flown: it goes when older than hold_us, when
 * |v x u_j| (t - t_seen) exceeds travel_max_m (a row of trees passed at speed would
 * otherwise leave phantoms ahead; flying straight at a pole keeps it), when it lies beyond
 * this scan's range (at or above e_clear), or when an obstacle reading replaces it. Any
 * obstacle reading of the element replaces it, a farther one too: a surface the element
 * keeps returning (a wall flown along) is not a point, and counting it down would bring a
 * phantom closer at the closing speed while the wall stays where it is. Every hold goes
 * when the element table is rebuilt or the frame has turned by more than
 * BF_BRAKE_HOLD_MAX_TURN_RAD from the holds' reference.
 */
typedef struct {
    float e_m[BF_OBSTACLE_MAX_ELEMENTS];        /**< held d - d_keep, m; BF_BRAKE_FAR = none */
    uint64_t seen_us[BF_OBSTACLE_MAX_ELEMENTS]; /**< receive time of the held reading, us
                                                     (meaningful where e_m holds one) */
    float rot[2];                               /**< frame -> NED (cos, sin) of the holds */
    int32_t used;                               /**< elements a hold stood in for, last scan */
} bf_brake_hold_t;

/** Derived constants of the layer (bf_brake_params_init). */
typedef struct {
    float d_keep_m;          /**< distance to keep from every obstacle, m */
    float delay_s;           /**< sensor + tracking delay added to the scan age, s */
    float gamma_per_s;       /**< barrier rate for obstacles, 1/s */
    float gamma_clear_per_s; /**< barrier rate for the sensor-range limit ("no obstacle"), 1/s */
    float accel_m_s2;        /**< a_brake, m/s^2 */
    float thrust_per_accel;  /**< k = hover_thrust / g, normalised thrust per m/s^2 */
} bf_brake_params_t;

/** What the layer did in one cycle (message frame). */
typedef struct {
    float correction[2];     /**< thrust added to the setpoint, normalised, message frame */
    float bound[2];          /**< A of the active constraints, normalised (0 if none) */
    float margin_m;          /**< h of the most violated closing element, m (0 if none acted) */
    int32_t active[2];       /**< element indices of the active constraints, -1 = none */
    int32_t infeasible;      /**< 1: no thrust meets every bound (see above) */
} bf_brake_result_t;

/** a_brake = frac * g * min(tan_tilt_max, sqrt(thr_max^2 - hover^2) / hover), m/s^2. */
float bf_brake_accel_m_s2(float tan_tilt_max, float thr_max, float hover_thrust, float frac);

/** Fill the derived constants (inputs validated by the caller). */
void bf_brake_params_init(bf_brake_params_t *p, float d_keep_m, float delay_s, float gamma_per_s,
                          float gamma_clear_per_s, float accel_m_s2, float hover_thrust);

/**
 * One cycle of the layer.
 * @param e        per element, d_j - d_keep (m), or BF_BRAKE_FAR (no constraint)
 * @param e_clear  the value of "no obstacle" elements, max_distance - d_keep (m): elements
 *                 at or above it use gamma_clear_per_s
 * @param dir_x    element unit vectors, message frame, x (north / forward)
 * @param dir_y    y (east / right)
 * @param vel      vehicle velocity, message frame, m/s [2]
 * @param thrust   setpoint + repulsion before braking, message frame, normalised [2]
 * @param tau_s    delay_s + age of the scan, s (> 0)
 * @return 1 if a constraint was violated and *out holds the correction, else 0 (out zeroed)
 */
int32_t bf_brake_solve(const bf_brake_params_t *p, const float *e, float e_clear,
                       const float *dir_x, const float *dir_y, const float vel[2],
                       const float thrust[2], float tau_s, bf_brake_result_t *out);

/**
 * 1 if no bound of the scan can be violated: |thrust| <= the smallest bound any element
 * could have, that of the nearest element (e_min) and of a "no obstacle" element (e_clear,
 * when include_clear), both closing at |vel| (A_j is non-increasing in v_j <= |vel| and
 * non-decreasing in e_j). An exact shortcut: bf_brake_solve would find nothing to do.
 * (Only a thrust below every bound passes, so the shortcut needs room: it cannot fire
 * while any bound is negative, inside d_keep.)
 */
int32_t bf_brake_cannot_act(const bf_brake_params_t *p, float e_min, float e_clear,
                            int32_t include_clear, const float vel[2], const float thrust[2],
                            float tau_s);

/** Drop every hold and take rot (frame -> NED, cos, sin) as the reference (seen_us is left
 *  as it is: bf_avoidance_init zeroes it once). */
void bf_brake_hold_reset(bf_brake_hold_t *h, const float rot[2]);

/** Drop every hold if rot has turned by more than BF_BRAKE_HOLD_MAX_TURN_RAD from the
 *  holds' reference (and take rot as the new one). */
void bf_brake_hold_check_turn(bf_brake_hold_t *h, const float rot[2]);

/**
 * Let held readings stand in for this scan's (see bf_brake_hold_t) and update the holds.
 * @param e        per element, d_j - d_keep (m) or BF_BRAKE_FAR, as bf_brake_solve takes
 *                 it; changed in place where a hold is nearer
 * @param e_clear  max_distance - d_keep (m): readings at or above it are not held
 * @param dir_x, dir_y  element unit vectors, message frame
 * @param vel      velocity, message frame, m/s [2]
 * @param now_us   receive time of this scan, us
 * @param hold_us  how long a reading is held, us
 * @param travel_max_m  a reading is held while |vel| age <= this, m
 * @param d_keep_m the dead-reckoned value is kept at or above -d_keep_m (distance 0)
 * @return the smallest e of the held readings used (BF_BRAKE_FAR if none)
 */
float bf_brake_hold_apply(bf_brake_hold_t *h, float *e, float e_clear, const float *dir_x,
                          const float *dir_y, const float vel[2], uint64_t now_us,
                          uint32_t hold_us, float travel_max_m, float d_keep_m);

#endif /* BAMBI_BF_BRAKE_H */
