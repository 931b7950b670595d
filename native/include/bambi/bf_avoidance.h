/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_avoidance.h
 * @brief The reactive avoidance module: OBSTACLE_DISTANCE in, repulsive NED
 *        thrust out, added to the thrust setpoint and saturated.
 *
 * Call order per control cycle: bf_avoidance_ingest() whenever a scan arrives
 * (sensor rate), bf_avoidance_thrust() then bf_avoidance_apply() every cycle.
 * All state lives in the caller-owned bf_avoidance_t; no globals, no malloc.
 *
 * Profiles:
 * - spec: repulsion F = -K (R/d_f - 1)+ * S / W with S = sum_j w_j^2 u_j, W = sum_j w_j^2,
 *   w_j = max(0, R/d_j - 1) (eq. 3.12, R = max_distance unless repulsion_range_m sets a
 *   shorter range): eq. 3.12's magnitude on the nearest (filtered) reading,
 *   scaled by the coherence |S| / W <= 1 of the scan, along -S. Direction and magnitude come
 *   from the same scan: a symmetric scan pushes along its axis, opposite obstacles cancel,
 *   one obstacle gives eq. 3.12 exactly. Plus the braking layer (bf_brake.h) whenever a
 *   velocity is passed to bf_avoidance_thrust().
 * - eq2018: the thesis's equations as printed: direction of sum_j w_j u_j (eq. 3.11), held
 *   when it vanishes, magnitude K (Dmax/d_f - 1) (eq. 3.12), optional eq. 3.9 approach term.
 * - thesis2018: bug-compatible replay of the 2018 PX4 patch.
 *
 * Stale-data policy (spec, eq2018): if no scan was ingested for more than timeout_us,
 * the repulsive thrust fades linearly to zero over fade_us (immediately when fade_us is
 * 0) and the report carries BF_AVOIDANCE_FLAG_STALE. The braking layer does not fade: it
 * keeps the last scan and counts its age into the delay, so a silent sensor holds the
 * vehicle back more and more (no data for long: no motion towards where obstacles were
 * or could be). The thesis2018 profile holds its last thrust forever, as the original
 * patch did.
 *
 * Hold (spec, hold_us > 0): each element keeps its nearest obstacle reading for hold_us or
 * hold_travel_m flown across the element, counted down by the closing speed, and it stands in
 * for a later scan that misses it (a pole between two rays): bf_brake_hold_t. Holds go when
 * the element table changes or the frame turns by more than 2.5 deg.
 *
 * Disturbance observer (spec, dist_tau_s > 0): from consecutive thrust() velocities and the
 * thrust the previous apply() put out, the acceleration the thrust does not explain,
 *   d = low-pass_tau( (v_k - v_k-1) / dt - (g / hover) T_out,k-1 ),  dt <= 0.2 s,
 * is added, as thrust (hover / g) d, to what the braking layer checks: a wind or drag
 * pushing towards an obstacle is braked against, not left to creep the vehicle in.
 *
 * Time: now_us never goes backwards. An ingest earlier than the last accepted scan or
 * thrust call is rejected (BF_ERR_INGEST_TIME), a thrust call earlier than the last
 * accepted scan or the previous thrust call too (BF_ERR_THRUST_TIME); neither changes any
 * state.
 */
#ifndef BAMBI_BF_AVOIDANCE_H
#define BAMBI_BF_AVOIDANCE_H

#include <stddef.h>
#include <stdint.h>
#include "bambi/bf_brake.h"
#include "bambi/bf_lpf.h"
#include "bambi/bf_obstacle.h"
#include "bambi/bf_status.h"

typedef enum {
    BF_PROFILE_SPEC = 0,       /**< consistent repulsion + braking layer, MAVLink-spec ingest */
    BF_PROFILE_THESIS2018 = 1, /**< bug-compatible replay of the 2018 PX4 patch */
    BF_PROFILE_EQ2018 = 2      /**< the thesis's equations as printed, MAVLink-spec ingest */
} bf_profile_t;

/* Report flags: the same bits as BAMBI_CA_STATUS_FLAGS in mavlink_defs/bambi.xml. */
#define BF_AVOIDANCE_FLAG_ACTIVE 1u
#define BF_AVOIDANCE_FLAG_STALE 2u
#define BF_AVOIDANCE_FLAG_SATURATED 4u
#define BF_AVOIDANCE_FLAG_PROFILE_THESIS2018 8u
#define BF_AVOIDANCE_FLAG_NO_DATA 16u
#define BF_AVOIDANCE_FLAG_BRAKING 32u       /**< the braking layer changed the setpoint */
#define BF_AVOIDANCE_FLAG_PROFILE_EQ2018 64u
#define BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE 128u /**< the braking bounds cannot all be met (boxed in) */
#define BF_AVOIDANCE_FLAG_BEARING_VALID 256u /**< obstacle_bearing_rad holds a direction (not on the wire) */
#define BF_AVOIDANCE_FLAG_HELD 512u /**< a held reading stood in for the last scan's (not on the wire) */

#define BF_AVOIDANCE_THESIS2018_GAIN 0.5f   /**< hard-coded gain of the original patch */
#define BF_AVOIDANCE_GRAVITY_M_S2 9.80665f
#define BF_AVOIDANCE_MAX_SPEED_M_S 1000.0f  /**< larger |velocity| components are rejected */
#define BF_AVOIDANCE_MIN_DISTANCE_M 0.01f   /**< magnitude uses max(d_filtered, this) */
/** Largest hold_us accepted, us, and hold_travel_m, m. */
#define BF_AVOIDANCE_HOLD_MAX_US 5000000u
#define BF_AVOIDANCE_HOLD_MAX_TRAVEL_M 20.0f
/** spec: apply() adds at most this many thr_max of repulsion to the setpoint (the saturation
 *  leaves at most thr_max anyway; a repulsion of hundreds would only cost the braking layer
 *  its precision). The thrust() output and the report keep the full eq. 3.12 magnitude. */
#define BF_AVOIDANCE_REPULSION_CAP 4.0f
/** Disturbance observer: consecutive thrust() calls further apart than this do not update it, us. */
#define BF_AVOIDANCE_OBS_MAX_DT_US 200000u
/** Disturbance observer: |estimate| per axis is clamped to this, m/s^2. */
#define BF_AVOIDANCE_OBS_MAX_M_S2 20.0f

/** Parameters. Defaults: bf_avoidance_config_default(). */
typedef struct {
    int32_t profile;             /**< bf_profile_t */
    float gain;                  /**< K: |F| = K (R/d_f - 1), normalised thrust; [0, 100]; default 0 (spec:
                                      the braking layer does the keeping off; see README) */
    float repulsion_range_m;     /**< spec: R of the weights R/d - 1, m, [0, 655]; 0 = the scan's
                                      max_distance (eq. 3.12 as printed); default 0 */
    float filter_sample_rate_hz; /**< rate of ingest calls for the distance filter, Hz; default 20 */
    float filter_cutoff_hz;      /**< Butterworth cutoff, Hz; 0 = filter off; default 0 */
    uint32_t timeout_us;         /**< scan age after which data is stale, us; default 500000 */
    uint32_t fade_us;            /**< stale thrust fades to 0 over this time, us; default 200000 */
    float tilt_max_rad;          /**< tilt limit of the saturation, rad, (0, pi/2); default 45 deg */
    float thr_max;               /**< MPC_THR_MAX, normalised, (0, 1]; default 1 */
    float approach_gain;         /**< weight of the eq. 3.9 approach term; 0 = off (default) */
    float hover_thrust;          /**< normalised hover thrust, converts m/s^2 to thrust, (0, thr_max); default 0.5 */
    /* braking layer (spec profile, bf_brake.h) */
    float d_keep_m;              /**< distance to keep from every obstacle, m, [0, 20]; default 1.0 */
    float delay_s;               /**< sensor + tracking delay on top of the scan age, s, [0, 5]; default 0.4 */
    float gamma_per_s;           /**< barrier rate towards obstacles, 1/s, (0, 100]; default 1.0 */
    float gamma_clear_per_s;     /**< barrier rate towards the sensor-range limit, 1/s, (0, 100]; default 2.5 */
    float brake_accel_frac;      /**< share of the saturation's deceleration planned with, (0, 1]; default 0.7 */
    int32_t brake_unseen;        /**< 1: "no obstacle" readings constrain at max_distance (never outrun
                                      the sensor); 0: only valid readings; default 1 */
    float dist_tau_s;            /**< time constant of the disturbance observer (wind, drag: the
                                      acceleration the thrust does not explain), s, [0, 10];
                                      0 = off; default 0.5 */
    uint32_t hold_us;            /**< braking layer: how long an element's nearest obstacle reading
                                      is held when later scans miss it (thin obstacles between
                                      rays; bf_brake_hold_t), us, [0, 5000000]; 0 = off; default 3000000 */
    float hold_travel_m;         /**< braking layer: a held reading goes once the vehicle has flown this far
                                      across the element's ray since (|v x u_j| x age), m, [0, 20]; default 0.5 */
} bf_avoidance_config_t;

/** What one cycle did; mirrors the COLLISION_AVOIDANCE_STATUS message. */
typedef struct {
    uint64_t time_us;                /**< now_us of the last thrust/apply call */
    float desired_thrust_ned[3];     /**< setpoint passed to the last apply, NED */
    float lowest_distance_m;         /**< nearest valid reading of the last scan (Dmax if none), m */
    float lowest_distance_filtered_m;/**< after the low-pass filter, m */
    float avoidance_thrust_ne[2];    /**< repulsive thrust of the last thrust call, NE */
    float brake_thrust_ne[2];        /**< braking correction of the last apply, NE (before saturation) */
    float brake_margin_m;            /**< stopping margin h of the element the layer acted on, m (0 if none) */
    float thrust_sp_ne[2];           /**< saturated result of the last apply, NE */
    float obstacle_bearing_rad;      /**< NED bearing of the obstacle, clockwise from north, [-pi, pi] */
    int32_t last_status;             /**< status of the last accepted ingest (rejections change nothing) */
    uint32_t valid_count;            /**< valid elements in the last scan */
    uint32_t flags;                  /**< BF_AVOIDANCE_FLAG_* */
} bf_avoidance_report_t;

/** Module state. Treat as opaque; allocate it yourself (static, stack or struct member). */
typedef struct {
    bf_avoidance_config_t cfg;
    bf_lpf_t lpf;
    bf_obstacle_table_t table;
    bf_avoidance_report_t report;
    bf_brake_params_t brake;
    float brake_e[BF_OBSTACLE_MAX_ELEMENTS]; /**< per element of the last scan: d_j - d_keep, m */
    bf_brake_hold_t hold;    /**< held readings of thin obstacles (spec, hold_us > 0) */
    float brake_e_clear;     /**< max_distance - d_keep of the last scan, m */
    float brake_e_min;       /**< nearest valid reading of the last scan - d_keep, m */
    float tan_tilt_max;
    float dmax_m;            /**< max_distance of the last scan, m */
    float rep_range_m;       /**< R of the last scan's repulsion weights, m (<= dmax_m) */
    float dir_ned[2];        /**< unit vector towards the obstacle, NED (eq2018/thesis2018: held) */
    float coherence;         /**< spec: |S| / W of the last scan, [0, 1] */
    float magnitude;         /**< |F| before staleness fading (thesis2018: the held thrust) */
    float scan_rot[2];       /**< cos, sin: message frame -> NED of the last scan */
    float vel_ne[2];         /**< velocity of the last thrust call, NE, m/s */
    float tau_s;             /**< delay_s + scan age at the last thrust call, s */
    float obs_vel_ne[2];     /**< disturbance observer: velocity of the last thrust call, m/s */
    float obs_thrust_ne[2];  /**< the horizontal thrust the last apply put out, normalised */
    float obs_dist_ne[2];    /**< estimated disturbance acceleration, NE, m/s^2 */
    float fade;              /**< stale-data factor of the last thrust call, [0, 1] */
    uint64_t last_ingest_us;
    uint64_t last_thrust_us;
    uint8_t have_scan;
    uint8_t have_dir;
    uint8_t have_vel;        /**< the last thrust call had a velocity */
    uint8_t have_thrust;
    uint8_t obs_have_vel;    /**< obs_vel_ne / last_thrust_us hold the previous cycle */
    uint8_t obs_have_out;    /**< obs_thrust_ne holds an apply output */
} bf_avoidance_t;

/** Fill *cfg_out with the defaults listed in bf_avoidance_config_t. */
bf_status_t bf_avoidance_config_default(bf_avoidance_config_t *cfg_out);

/** Validate a configuration without touching any state. @return BF_OK or BF_ERR_CONFIG_* */
bf_status_t bf_avoidance_config_check(const bf_avoidance_config_t *cfg);

/** Validate cfg, then reset *av to "no data" with that configuration (av untouched on error). */
bf_status_t bf_avoidance_init(bf_avoidance_t *av, const bf_avoidance_config_t *cfg);

/**
 * Ingest one scan.
 * @param yaw_rad vehicle yaw, NED (clockwise from north), rad; rotates BODY_FRD scans
 * @param now_us  receive time, us, monotonic (the message's time_usec is not trusted)
 * @return BF_OK, BF_INFO_NO_VALID, or an error (state untouched)
 */
bf_status_t bf_avoidance_ingest(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                                uint64_t now_us);

/**
 * Repulsive thrust for this cycle.
 * @param vel_ned        vehicle velocity [3], m/s, NED; may be NULL (approach term then off)
 * @param thrust_ne_out  [2] repulsive thrust, NE, normalised
 * @return BF_OK, BF_INFO_STALE, BF_INFO_NO_DATA, or an error (nothing written)
 */
bf_status_t bf_avoidance_thrust(bf_avoidance_t *av, uint64_t now_us, const float *vel_ned,
                                float thrust_ne_out[2]);

/**
 * Add the last repulsive thrust to the setpoint, brake (spec, with a velocity), saturate
 * (listing 3.3; when the braking layer acted, its direction keeps priority: the component
 * across it is cut first).
 * @param thrust_sp_ned      [3] position-controller thrust setpoint, NED, normalised
 * @param thrust_sp_out_ned  [3] result, NED
 * @return BF_OK, BF_INFO_SATURATED, or an error (nothing written)
 */
bf_status_t bf_avoidance_apply(bf_avoidance_t *av, const float thrust_sp_ned[3],
                               float thrust_sp_out_ned[3]);

/** Copy the report of the last cycle. */
bf_status_t bf_avoidance_get_report(const bf_avoidance_t *av, bf_avoidance_report_t *report_out);

/**
 * Run n cycles of ingest -> thrust -> apply through one module state.
 * A rejected scan leaves the state untouched and the cycle continues with the
 * thrust and apply steps. Arrays are row-major, one row per cycle.
 * @param vel_ned        n x 3, may be NULL
 * @param thrust_sp_ned  n x 3 setpoints; may be NULL only together with thrust_sp_out
 * @param thrust_ne_out  n x 2 repulsive thrust
 * @param thrust_sp_out  n x 3 saturated setpoints; may be NULL (apply skipped)
 * @param distance_out   n x 2 (raw, filtered nearest distance, m); may be NULL
 * @param status_out     n x 3 int32 (ingest, thrust, apply status); may be NULL
 * @return BF_OK or BF_ERR_NULL for a missing required array
 */
bf_status_t bf_avoidance_batch(bf_avoidance_t *av, size_t n, const bf_obstacle_msg_t *msgs,
                               const float *yaw_rad, const uint64_t *now_us,
                               const float *vel_ned, const float *thrust_sp_ned,
                               float *thrust_ne_out, float *thrust_sp_out,
                               float *distance_out, int32_t *status_out);

#endif /* BAMBI_BF_AVOIDANCE_H */
