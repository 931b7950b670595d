/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_avoidance.h"
#include "bambi/bf_math.h"
#include "bambi/bf_saturate.h"

bf_status_t bf_avoidance_config_default(bf_avoidance_config_t *cfg_out)
{
    if (cfg_out == 0) {
        return BF_ERR_NULL;
    }
    cfg_out->profile = BF_PROFILE_SPEC;
    cfg_out->gain = 0.0f;
    cfg_out->repulsion_range_m = 0.0f;
    cfg_out->filter_sample_rate_hz = 20.0f;
    cfg_out->filter_cutoff_hz = 0.0f;
    cfg_out->timeout_us = 500000u;
    cfg_out->fade_us = 200000u;
    cfg_out->tilt_max_rad = 45.0f * BF_DEG_TO_RAD_F;
    cfg_out->thr_max = 1.0f;
    cfg_out->approach_gain = 0.0f;
    cfg_out->hover_thrust = 0.5f;
    cfg_out->d_keep_m = 1.0f;
    cfg_out->delay_s = 0.4f;
    cfg_out->gamma_per_s = 1.0f;
    cfg_out->gamma_clear_per_s = 2.5f;
    cfg_out->brake_accel_frac = 0.7f;
    cfg_out->brake_unseen = 1;
    cfg_out->dist_tau_s = 0.5f;
    cfg_out->hold_us = 3000000u;
    cfg_out->hold_travel_m = 0.5f;
    return BF_OK;
}

static int bf_in_range(float x, float lo, float hi)
{
    return bf_math_isfinite(x) && x >= lo && x <= hi;
}

static int bf_profile_known(int32_t profile)
{
    return profile == BF_PROFILE_SPEC || profile == BF_PROFILE_THESIS2018 ||
           profile == BF_PROFILE_EQ2018;
}

static bf_status_t bf_brake_config_check(const bf_avoidance_config_t *cfg)
{
    const int ok = bf_in_range(cfg->d_keep_m, 0.0f, 20.0f) && bf_in_range(cfg->delay_s, 0.0f, 5.0f) &&
                   bf_in_range(cfg->gamma_per_s, 0.0f, 100.0f) && cfg->gamma_per_s > 0.0f &&
                   bf_in_range(cfg->gamma_clear_per_s, 0.0f, 100.0f) && cfg->gamma_clear_per_s > 0.0f &&
                   bf_in_range(cfg->brake_accel_frac, 0.0f, 1.0f) && cfg->brake_accel_frac > 0.0f &&
                   (cfg->brake_unseen == 0 || cfg->brake_unseen == 1) &&
                   bf_in_range(cfg->dist_tau_s, 0.0f, 10.0f) && cfg->hold_us <= BF_AVOIDANCE_HOLD_MAX_US &&
                   bf_in_range(cfg->hold_travel_m, 0.0f, BF_AVOIDANCE_HOLD_MAX_TRAVEL_M);
    if (!ok) {
        return BF_ERR_CONFIG_BRAKE;
    }
    /* spec brakes with the thrust left above hover: there must be some */
    if (cfg->profile == BF_PROFILE_SPEC && !(cfg->hover_thrust < cfg->thr_max)) {
        return BF_ERR_CONFIG_BRAKE;
    }
    return BF_OK;
}

bf_status_t bf_avoidance_config_check(const bf_avoidance_config_t *cfg)
{
    if (cfg == 0) {
        return BF_ERR_NULL;
    }
    if (!bf_profile_known(cfg->profile)) {
        return BF_ERR_CONFIG_PROFILE;
    }
    if (!bf_in_range(cfg->gain, 0.0f, 100.0f) || !bf_in_range(cfg->repulsion_range_m, 0.0f, 655.0f)) {
        return BF_ERR_CONFIG_GAIN;
    }
    if (bf_lpf_check(cfg->filter_sample_rate_hz, cfg->filter_cutoff_hz) != BF_OK) {
        return BF_ERR_CONFIG_FILTER;
    }
    if (cfg->timeout_us == 0u) {
        return BF_ERR_CONFIG_TIMEOUT;
    }
    if (!bf_in_range(cfg->tilt_max_rad, 0.0f, 0.5f * BF_PI_F) || !(cfg->tilt_max_rad > 0.0f) ||
        !(cfg->tilt_max_rad < 0.5f * BF_PI_F)) {
        return BF_ERR_CONFIG_TILT;
    }
    if (!bf_in_range(cfg->thr_max, 0.0f, 1.0f) || !(cfg->thr_max > 0.0f)) {
        return BF_ERR_CONFIG_THR_MAX;
    }
    if (!bf_in_range(cfg->approach_gain, 0.0f, 100.0f) ||
        !bf_in_range(cfg->hover_thrust, 0.0f, 1.0f) || !(cfg->hover_thrust > 0.0f)) {
        return BF_ERR_CONFIG_APPROACH;
    }
    return bf_brake_config_check(cfg);
}

static uint32_t bf_profile_flag(int32_t profile)
{
    if (profile == BF_PROFILE_THESIS2018) {
        return BF_AVOIDANCE_FLAG_PROFILE_THESIS2018;
    }
    return profile == BF_PROFILE_EQ2018 ? BF_AVOIDANCE_FLAG_PROFILE_EQ2018 : 0u;
}

static void bf_report_reset(bf_avoidance_report_t *r, int32_t profile)
{
    r->time_us = 0u;
    for (int i = 0; i < 3; ++i) {
        r->desired_thrust_ned[i] = 0.0f;
    }
    r->lowest_distance_m = 0.0f;
    r->lowest_distance_filtered_m = 0.0f;
    r->avoidance_thrust_ne[0] = r->avoidance_thrust_ne[1] = 0.0f;
    r->brake_thrust_ne[0] = r->brake_thrust_ne[1] = 0.0f;
    r->brake_margin_m = 0.0f;
    r->thrust_sp_ne[0] = r->thrust_sp_ne[1] = 0.0f;
    r->obstacle_bearing_rad = 0.0f;
    r->last_status = BF_OK;
    r->valid_count = 0u;
    r->flags = BF_AVOIDANCE_FLAG_NO_DATA | bf_profile_flag(profile);
}

bf_status_t bf_avoidance_init(bf_avoidance_t *av, const bf_avoidance_config_t *cfg)
{
    if (av == 0) {
        return BF_ERR_NULL;
    }
    const bf_status_t st = bf_avoidance_config_check(cfg);
    if (st != BF_OK) {
        return st;
    }
    av->cfg = *cfg;
    /* The 2018 patch had its filter compiled out. */
    const float cutoff = cfg->profile == BF_PROFILE_THESIS2018 ? 0.0f : cfg->filter_cutoff_hz;
    (void)bf_lpf_init(&av->lpf, cfg->filter_sample_rate_hz, cutoff);
    av->table.key_layout = -1;
    av->table.key_increment_deg = 0.0f;
    av->table.key_offset_deg = 0.0f;
    float s, c;
    bf_math_sincos_rad(cfg->tilt_max_rad, &s, &c);
    av->tan_tilt_max = s / c;
    const float a_brake = bf_brake_accel_m_s2(av->tan_tilt_max, cfg->thr_max, cfg->hover_thrust,
                                              cfg->brake_accel_frac);
    bf_brake_params_init(&av->brake, cfg->d_keep_m, cfg->delay_s, cfg->gamma_per_s,
                         cfg->gamma_clear_per_s, a_brake, cfg->hover_thrust);
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        av->brake_e[j] = BF_BRAKE_FAR;
    }
    av->brake_e_clear = BF_BRAKE_FAR;
    av->brake_e_min = BF_BRAKE_FAR;
    const float no_turn[2] = {1.0f, 0.0f};
    bf_brake_hold_reset(&av->hold, no_turn);
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        av->hold.seen_us[j] = 0u; /* defined bytes from init on (never read without a hold) */
    }
    av->dmax_m = 0.0f;
    av->rep_range_m = 0.0f;
    av->dir_ned[0] = av->dir_ned[1] = 0.0f;
    av->coherence = 0.0f;
    av->magnitude = 0.0f;
    av->scan_rot[0] = 1.0f;
    av->scan_rot[1] = 0.0f;
    av->vel_ne[0] = av->vel_ne[1] = 0.0f;
    av->tau_s = cfg->delay_s;
    for (int i = 0; i < 2; ++i) {
        av->obs_vel_ne[i] = av->obs_thrust_ne[i] = av->obs_dist_ne[i] = 0.0f;
    }
    av->obs_have_vel = 0u;
    av->obs_have_out = 0u;
    av->fade = 0.0f;
    av->last_ingest_us = 0u;
    av->last_thrust_us = 0u;
    av->have_scan = 0u;
    av->have_dir = 0u;
    av->have_vel = 0u;
    av->have_thrust = 0u;
    bf_report_reset(&av->report, cfg->profile);
    return BF_OK;
}

static int32_t bf_layout(int32_t profile)
{
    return profile == BF_PROFILE_THESIS2018 ? BF_OBSTACLE_LAYOUT_THESIS2018 : BF_OBSTACLE_LAYOUT_SPEC;
}

static bf_status_t bf_ingest_check(const bf_avoidance_t *av, const bf_obstacle_msg_t *msg,
                                   float yaw_rad, uint64_t now_us)
{
    if (av == 0 || msg == 0) {
        return BF_ERR_NULL;
    }
    const bf_status_t st = bf_obstacle_check(msg, bf_layout(av->cfg.profile));
    if (st != BF_OK) {
        return st;
    }
    if (!bf_in_range(yaw_rad, -1.0e6f, 1.0e6f)) {
        return BF_ERR_INGEST_YAW;
    }
    if ((av->have_scan && now_us < av->last_ingest_us) ||
        (av->have_thrust && now_us < av->last_thrust_us)) {
        return BF_ERR_INGEST_TIME;
    }
    return BF_OK;
}

/* Rotation message frame -> NED (cos, sin): the vehicle yaw for body-frame scans. */
static void bf_scan_rotation(const bf_obstacle_msg_t *msg, int32_t profile, float yaw_rad,
                             float rot[2])
{
    const int body = profile == BF_PROFILE_THESIS2018 || msg->frame == BF_MAV_FRAME_BODY_FRD;
    if (!body) {
        rot[0] = 1.0f;
        rot[1] = 0.0f;
        return;
    }
    bf_math_sincos_rad(yaw_rad, &rot[1], &rot[0]);
}

static void bf_rotate(const float rot[2], float x, float y, float out[2])
{
    out[0] = rot[0] * x - rot[1] * y;
    out[1] = rot[1] * x + rot[0] * y;
}

/* Inverse rotation: NED -> message frame. */
static void bf_unrotate(const float rot[2], float n, float e, float out[2])
{
    out[0] = rot[0] * n + rot[1] * e;
    out[1] = -rot[1] * n + rot[0] * e;
}

/* Raw and filtered nearest distance, and eq. 3.12's magnitude K (Dmax/d_f - 1)+. */
static void bf_ingest_magnitude(bf_avoidance_t *av, float nearest_cm)
{
    const float d_raw_m = nearest_cm * 0.01f;
    const float d_f_m = bf_lpf_apply(&av->lpf, d_raw_m);
    av->report.lowest_distance_m = d_raw_m;
    av->report.lowest_distance_filtered_m = d_f_m;
    const float d_use = d_f_m > BF_AVOIDANCE_MIN_DISTANCE_M ? d_f_m : BF_AVOIDANCE_MIN_DISTANCE_M;
    const float w = av->rep_range_m / d_use - 1.0f;
    av->magnitude = w > 0.0f ? av->cfg.gain * w : 0.0f;
}

/* Held readings stand in for this scan's where nearer (bf_brake_hold_t). A rebuilt
 * table has other elements in other directions, so it drops every hold. */
static void bf_ingest_hold(bf_avoidance_t *av, uint64_t now_us, int32_t rebuilt)
{
    bf_brake_hold_t *h = &av->hold;
    if (av->cfg.hold_us == 0u) {
        h->used = 0;
        return;
    }
    if (rebuilt) {
        bf_brake_hold_reset(h, av->scan_rot);
    } else {
        bf_brake_hold_check_turn(h, av->scan_rot);
    }
    float v_msg[2] = {0.0f, 0.0f};
    if (av->have_vel) {
        bf_unrotate(av->scan_rot, av->vel_ne[0], av->vel_ne[1], v_msg);
    }
    const float lowest = bf_brake_hold_apply(h, av->brake_e, av->brake_e_clear, av->table.dir_x,
                                             av->table.dir_y, v_msg, now_us, av->cfg.hold_us,
                                             av->cfg.hold_travel_m, av->brake.d_keep_m);
    av->brake_e_min = lowest < av->brake_e_min ? lowest : av->brake_e_min;
}

static void bf_ingest_spec(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                           uint64_t now_us, int32_t rebuilt, bf_obstacle_scan_t *scan)
{
    const bf_brake_params_t *b = &av->brake;
    bf_obstacle_dist_map_t map;
    map.scale_per_cm = 0.01f;
    map.offset = -b->d_keep_m;
    map.far = BF_BRAKE_FAR;
    map.include_clear = av->cfg.brake_unseen;
    const float range_cm = av->cfg.repulsion_range_m * 100.0f;
    bf_obstacle_scan_spec(msg, &av->table, range_cm, &map, scan, av->brake_e);
    /* the magnitude's R: the same choice the scan made (0 or beyond max: max_distance) */
    av->rep_range_m = range_cm > 0.0f && range_cm < (float)msg->max_distance_cm ? range_cm * 0.01f
                                                                                 : av->dmax_m;
    /* the same arithmetic as the map's, so "no obstacle" elements compare equal */
    av->brake_e_clear = map.scale_per_cm * (float)msg->max_distance_cm + map.offset;
    av->brake_e_min = scan->valid_count > 0u ? map.scale_per_cm * scan->nearest_cm + map.offset
                                             : BF_BRAKE_FAR;
    bf_scan_rotation(msg, BF_PROFILE_SPEC, yaw_rad, av->scan_rot);
    bf_ingest_hold(av, now_us, rebuilt);
    float sum_ned[2];
    bf_rotate(av->scan_rot, scan->sum_x, scan->sum_y, sum_ned);
    const float norm = bf_math_sqrt(sum_ned[0] * sum_ned[0] + sum_ned[1] * sum_ned[1]);
    /* No hold: the direction is this scan's or none, so no result depends on history. */
    av->have_dir = norm > 0.0f ? 1u : 0u;
    av->dir_ned[0] = norm > 0.0f ? sum_ned[0] / norm : 0.0f;
    av->dir_ned[1] = norm > 0.0f ? sum_ned[1] / norm : 0.0f;
    /* |S| <= W in exact arithmetic; the clamp absorbs the table's rounding */
    const float coh = norm > 0.0f ? norm / scan->weight_sum : 0.0f;
    av->coherence = coh < 1.0f ? coh : 1.0f;
    bf_ingest_magnitude(av, scan->nearest_cm);
}

static void bf_ingest_eq2018(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                             bf_obstacle_scan_t *scan)
{
    bf_obstacle_scan_eq2018(msg, &av->table, scan);
    bf_scan_rotation(msg, BF_PROFILE_EQ2018, yaw_rad, av->scan_rot);
    float sum_ned[2];
    bf_rotate(av->scan_rot, scan->sum_x, scan->sum_y, sum_ned);
    const float norm = bf_math_sqrt(sum_ned[0] * sum_ned[0] + sum_ned[1] * sum_ned[1]);
    if (norm > 0.0f) {
        av->dir_ned[0] = sum_ned[0] / norm;
        av->dir_ned[1] = sum_ned[1] / norm;
        av->have_dir = 1u;
    }
    bf_ingest_magnitude(av, scan->nearest_cm);
}

static void bf_ingest_thesis2018(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                                 bf_obstacle_scan_t *scan)
{
    bf_obstacle_scan_thesis2018(msg, &av->table, scan);
    if (scan->valid_count > 0u) {
        /* beta_loc = pi/2 - atan2(N, E) as a unit vector: (N, E) / |(N, E)|,
         * and atan2(0, 0) = 0 gives beta_loc = pi/2, "obstacle on the right". */
        const float norm = bf_math_sqrt(scan->sum_x * scan->sum_x + scan->sum_y * scan->sum_y);
        const float bx = norm > 0.0f ? scan->sum_x / norm : 0.0f;
        const float by = norm > 0.0f ? scan->sum_y / norm : 1.0f;
        bf_scan_rotation(msg, BF_PROFILE_THESIS2018, yaw_rad, av->scan_rot);
        bf_rotate(av->scan_rot, bx, by, av->dir_ned);
        av->have_dir = 1u;
    }
    const float d_low_cm = scan->nearest_cm;
    av->report.lowest_distance_m = d_low_cm * 0.01f;
    av->report.lowest_distance_filtered_m = d_low_cm * 0.01f;
    const float w = (float)msg->max_distance_cm / d_low_cm - 1.0f;
    av->magnitude = w > 0.0f ? BF_AVOIDANCE_THESIS2018_GAIN * w : 0.0f;
}

bf_status_t bf_avoidance_ingest(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                                uint64_t now_us)
{
    const bf_status_t st = bf_ingest_check(av, msg, yaw_rad, now_us);
    if (st != BF_OK) {
        return st; /* a rejected scan must not change anything, not even the report */
    }
    const int32_t rebuilt = bf_obstacle_table_update(&av->table, msg, bf_layout(av->cfg.profile));
    bf_obstacle_scan_t scan;
    av->dmax_m = (float)msg->max_distance_cm * 0.01f;
    av->rep_range_m = av->dmax_m;
    if (av->cfg.profile == BF_PROFILE_SPEC) {
        bf_ingest_spec(av, msg, yaw_rad, now_us, rebuilt, &scan);
    } else if (av->cfg.profile == BF_PROFILE_EQ2018) {
        bf_ingest_eq2018(av, msg, yaw_rad, &scan);
    } else {
        bf_ingest_thesis2018(av, msg, yaw_rad, &scan);
    }
    av->have_scan = 1u;
    av->last_ingest_us = now_us;
    av->report.valid_count = scan.valid_count;
    av->report.flags &= ~(BF_AVOIDANCE_FLAG_NO_DATA | BF_AVOIDANCE_FLAG_HELD);
    av->report.flags |= av->hold.used > 0 ? BF_AVOIDANCE_FLAG_HELD : 0u;
    const bf_status_t out = scan.valid_count > 0u ? BF_OK : BF_INFO_NO_VALID;
    av->report.last_status = out;
    return out;
}

/* Linear fade from 1 at the timeout to 0 at timeout + fade. */
static float bf_stale_factor(const bf_avoidance_config_t *cfg, uint64_t age_us)
{
    if (age_us <= cfg->timeout_us) {
        return 1.0f;
    }
    const uint64_t late_us = age_us - cfg->timeout_us;
    if (cfg->fade_us == 0u || late_us >= cfg->fade_us) {
        return 0.0f;
    }
    return 1.0f - (float)(uint32_t)late_us / (float)cfg->fade_us;
}

/* Eq. 3.9: a_req = v0^2 / (2 d), v0 = closing speed towards the obstacle,
 * converted to normalised thrust through hover_thrust / g. */
static float bf_approach_term(const bf_avoidance_t *av, const float *vel_ned)
{
    if (vel_ned == 0 || !(av->cfg.approach_gain > 0.0f) || !av->have_dir) {
        return 0.0f;
    }
    const float closing = vel_ned[0] * av->dir_ned[0] + vel_ned[1] * av->dir_ned[1];
    if (!(closing > 0.0f)) {
        return 0.0f;
    }
    /* Nothing inside the sensor range in the last scan: nothing to brake for. The
     * test is on the raw reading, not the filtered one: the filter of an empty scene
     * settles a rounding error below Dmax and would keep the term alive. Both sides
     * are whole centimetres times 0.01f; rounding is monotonic and distinct uint16
     * values give distinct results, so the comparison is exact. */
    if (!(av->report.lowest_distance_m < av->dmax_m)) {
        return 0.0f;
    }
    const float d_f = av->report.lowest_distance_filtered_m;
    const float d = d_f > BF_AVOIDANCE_MIN_DISTANCE_M ? d_f : BF_AVOIDANCE_MIN_DISTANCE_M;
    const float a_req = closing * closing / (2.0f * d);
    return av->cfg.approach_gain * a_req * av->cfg.hover_thrust / BF_AVOIDANCE_GRAVITY_M_S2;
}

static bf_status_t bf_thrust_check(const bf_avoidance_t *av, uint64_t now_us, const float *vel_ned,
                                   const float *thrust_ne_out)
{
    if (av == 0 || thrust_ne_out == 0) {
        return BF_ERR_NULL;
    }
    if (vel_ned != 0) {
        for (int i = 0; i < 3; ++i) {
            if (!bf_in_range(vel_ned[i], -BF_AVOIDANCE_MAX_SPEED_M_S, BF_AVOIDANCE_MAX_SPEED_M_S)) {
                return BF_ERR_THRUST_VELOCITY;
            }
        }
    }
    if ((av->have_scan && now_us < av->last_ingest_us) ||
        (av->have_thrust && now_us < av->last_thrust_us)) {
        return BF_ERR_THRUST_TIME;
    }
    return BF_OK;
}

static void bf_set_flag(uint32_t *flags, uint32_t bit, int on)
{
    *flags = on ? (*flags | bit) : (*flags & ~bit);
}

/* Scan age in seconds for the braking delay (only used while the data is fresh or
 * fading, so the uint32 clamp never bites in use). */
static float bf_age_s(uint64_t age_us)
{
    const uint32_t a = age_us > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)age_us;
    return (float)a * 1.0e-6f;
}

/* Magnitude of this cycle (before the direction), status and fade; age in *age_us. */
static bf_status_t bf_thrust_magnitude(bf_avoidance_t *av, uint64_t now_us, const float *vel_ned,
                                       float *mag_out, uint64_t *age_us)
{
    *age_us = now_us - av->last_ingest_us; /* >= 0: checked */
    if (av->cfg.profile == BF_PROFILE_THESIS2018) {
        av->fade = 1.0f;
        *mag_out = av->magnitude; /* the original held its thrust forever */
        return BF_OK;
    }
    av->fade = bf_stale_factor(&av->cfg, *age_us);
    const float coh = av->cfg.profile == BF_PROFILE_SPEC ? av->coherence : 1.0f;
    *mag_out = (av->magnitude + bf_approach_term(av, vel_ned)) * coh * av->fade;
    return *age_us > av->cfg.timeout_us ? BF_INFO_STALE : BF_OK;
}

/* One step of the disturbance observer (before last_thrust_us moves on). */
static void bf_observe(bf_avoidance_t *av, uint64_t now_us, const float *vel_ned)
{
    if (vel_ned == 0 || av->cfg.profile != BF_PROFILE_SPEC || !(av->cfg.dist_tau_s > 0.0f)) {
        av->obs_have_vel = 0u;
        return;
    }
    const uint64_t dt_us = now_us - av->last_thrust_us; /* >= 0: checked */
    if (av->obs_have_vel && av->obs_have_out && dt_us > 0u && dt_us <= BF_AVOIDANCE_OBS_MAX_DT_US) {
        const float dt = (float)(uint32_t)dt_us * 1.0e-6f;
        const float alpha = dt / (av->cfg.dist_tau_s + dt);
        const float g_per_thrust = BF_AVOIDANCE_GRAVITY_M_S2 / av->cfg.hover_thrust;
        for (int i = 0; i < 2; ++i) {
            const float raw = (vel_ned[i] - av->obs_vel_ne[i]) / dt - g_per_thrust * av->obs_thrust_ne[i];
            const float d = av->obs_dist_ne[i] + alpha * (raw - av->obs_dist_ne[i]);
            const float cap = BF_AVOIDANCE_OBS_MAX_M_S2;
            av->obs_dist_ne[i] = d > cap ? cap : (d < -cap ? -cap : d);
        }
    }
    av->obs_vel_ne[0] = vel_ned[0];
    av->obs_vel_ne[1] = vel_ned[1];
    av->obs_have_vel = 1u;
}

bf_status_t bf_avoidance_thrust(bf_avoidance_t *av, uint64_t now_us, const float *vel_ned,
                                float thrust_ne_out[2])
{
    const bf_status_t chk = bf_thrust_check(av, now_us, vel_ned, thrust_ne_out);
    if (chk != BF_OK) {
        return chk;
    }
    bf_status_t st = BF_INFO_NO_DATA;
    float mag = 0.0f;
    uint64_t age_us = 0u;
    av->fade = 0.0f;
    if (av->have_scan) {
        st = bf_thrust_magnitude(av, now_us, vel_ned, &mag, &age_us);
    }
    const float fn = av->have_dir ? -av->dir_ned[0] * mag : 0.0f;
    const float fe = av->have_dir ? -av->dir_ned[1] * mag : 0.0f;
    thrust_ne_out[0] = fn;
    thrust_ne_out[1] = fe;
    av->have_vel = vel_ned != 0 ? 1u : 0u;
    av->vel_ne[0] = vel_ned != 0 ? vel_ned[0] : 0.0f;
    av->vel_ne[1] = vel_ned != 0 ? vel_ned[1] : 0.0f;
    av->tau_s = av->cfg.delay_s + bf_age_s(age_us);
    bf_observe(av, now_us, vel_ned);
    av->last_thrust_us = now_us;
    av->have_thrust = 1u;
    bf_avoidance_report_t *r = &av->report;
    r->time_us = now_us;
    r->avoidance_thrust_ne[0] = fn;
    r->avoidance_thrust_ne[1] = fe;
    bf_set_flag(&r->flags, BF_AVOIDANCE_FLAG_BEARING_VALID, av->have_dir);
    bf_set_flag(&r->flags, BF_AVOIDANCE_FLAG_ACTIVE, fn > 0.0f || fn < 0.0f || fe > 0.0f || fe < 0.0f);
    bf_set_flag(&r->flags, BF_AVOIDANCE_FLAG_STALE, st == BF_INFO_STALE);
    return st;
}

/* The braking layer on setpoint + repulsion t0 (NE); writes the NE correction (faded)
 * and the saturation's priority direction (zero unless the most violated bound asks
 * for a push away); returns 1 if it acted. */
static int bf_apply_brake(bf_avoidance_t *av, const float t0_ne[2], float corr_ne[2],
                          float keep_ne[2])
{
    corr_ne[0] = corr_ne[1] = 0.0f;
    keep_ne[0] = keep_ne[1] = 0.0f;
    bf_set_flag(&av->report.flags, BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE, 0);
    av->report.brake_margin_m = 0.0f;
    /* No fade here: stale data is data about obstacles that have not gone away, and the
     * scan age already lengthens tau, so the longer the sensor is silent the harder the
     * layer holds the vehicle back (no data for long: no motion, as PX4 does). */
    if (av->cfg.profile != BF_PROFILE_SPEC || !av->have_vel || !av->have_scan) {
        return 0;
    }
    /* what the braking bounds are checked against: the thrust plus the disturbance the
     * observer sees, as thrust (both accelerate the vehicle towards the obstacle) */
    const float k = av->brake.thrust_per_accel;
    float v_msg[2], t_msg[2];
    bf_unrotate(av->scan_rot, av->vel_ne[0], av->vel_ne[1], v_msg);
    bf_unrotate(av->scan_rot, t0_ne[0] + k * av->obs_dist_ne[0], t0_ne[1] + k * av->obs_dist_ne[1],
                t_msg);
    /* the e_clear bound always takes part: besides "no obstacle" readings (brake_unseen), a
     * valid reading at exactly max_distance sits at e_clear with gamma_clear, whose bound can
     * be the lowest of all when gamma_clear < gamma */
    if (bf_brake_cannot_act(&av->brake, av->brake_e_min, av->brake_e_clear, 1, v_msg, t_msg,
                            av->tau_s)) {
        return 0; /* open space: an O(1) test instead of the element passes */
    }
    bf_brake_result_t res;
    if (!bf_brake_solve(&av->brake, av->brake_e, av->brake_e_clear, av->table.dir_x,
                        av->table.dir_y, v_msg, t_msg, av->tau_s, &res)) {
        return 0;
    }
    bf_rotate(av->scan_rot, res.correction[0], res.correction[1], corr_ne);
    /* saturation priority for a single bound asking for a push away (a vertex of two is
     * scaled as a whole, which keeps a symmetric pair symmetric) */
    if (res.active[1] < 0 && res.bound[0] < 0.0f) {
        const int32_t j = res.active[0];
        bf_rotate(av->scan_rot, -av->table.dir_x[j], -av->table.dir_y[j], keep_ne);
    }
    av->report.brake_margin_m = res.margin_m;
    bf_set_flag(&av->report.flags, BF_AVOIDANCE_FLAG_BRAKE_INFEASIBLE, res.infeasible);
    return 1;
}

/* The repulsion apply() adds: the last thrust() output, in spec limited in norm to
 * BF_AVOIDANCE_REPULSION_CAP thr_max. */
static void bf_apply_repulsion(const bf_avoidance_t *av, float rep[2])
{
    const float *f = av->report.avoidance_thrust_ne;
    rep[0] = f[0];
    rep[1] = f[1];
    if (av->cfg.profile != BF_PROFILE_SPEC) {
        return;
    }
    const float cap = BF_AVOIDANCE_REPULSION_CAP * av->cfg.thr_max;
    const float norm = bf_math_sqrt(f[0] * f[0] + f[1] * f[1]);
    if (norm > cap) {
        rep[0] = f[0] * (cap / norm);
        rep[1] = f[1] * (cap / norm);
    }
}

bf_status_t bf_avoidance_apply(bf_avoidance_t *av, const float thrust_sp_ned[3],
                               float thrust_sp_out_ned[3])
{
    if (av == 0) {
        return BF_ERR_NULL;
    }
    float out[3];
    bf_status_t st = bf_saturate_check(thrust_sp_ned);
    if (st != BF_OK || thrust_sp_out_ned == 0) {
        return st != BF_OK ? st : BF_ERR_NULL;
    }
    bf_avoidance_report_t *r = &av->report;
    float rep[2];
    bf_apply_repulsion(av, rep);
    const float t0[2] = {thrust_sp_ned[0] + rep[0], thrust_sp_ned[1] + rep[1]};
    float corr[2], keep[2];
    const int braked = bf_apply_brake(av, t0, corr, keep);
    const int prio = keep[0] > 0.0f || keep[0] < 0.0f || keep[1] > 0.0f || keep[1] < 0.0f;
    st = bf_saturate_apply(thrust_sp_ned, rep, braked ? corr : 0, prio ? keep : 0,
                           av->tan_tilt_max, av->cfg.thr_max, out);
    for (int i = 0; i < 3; ++i) {
        r->desired_thrust_ned[i] = thrust_sp_ned[i];
        thrust_sp_out_ned[i] = out[i];
    }
    r->brake_thrust_ne[0] = corr[0];
    r->brake_thrust_ne[1] = corr[1];
    r->thrust_sp_ne[0] = out[0];
    r->thrust_sp_ne[1] = out[1];
    av->obs_thrust_ne[0] = out[0];
    av->obs_thrust_ne[1] = out[1];
    av->obs_have_out = 1u;
    bf_set_flag(&r->flags, BF_AVOIDANCE_FLAG_SATURATED, st == BF_INFO_SATURATED);
    bf_set_flag(&r->flags, BF_AVOIDANCE_FLAG_BRAKING, braked);
    return st;
}

bf_status_t bf_avoidance_get_report(const bf_avoidance_t *av, bf_avoidance_report_t *report_out)
{
    if (av == 0 || report_out == 0) {
        return BF_ERR_NULL;
    }
    *report_out = av->report;
    /* Derived here rather than every cycle: only a reader of the report needs it. */
    report_out->obstacle_bearing_rad =
        av->have_dir ? bf_math_atan2(av->dir_ned[1], av->dir_ned[0]) : 0.0f;
    return BF_OK;
}

static void bf_batch_cycle(bf_avoidance_t *av, size_t k, const bf_obstacle_msg_t *msgs,
                           const float *yaw_rad, const uint64_t *now_us, const float *vel_ned,
                           const float *thrust_sp_ned, float *thrust_ne_out, float *thrust_sp_out,
                           float *distance_out, int32_t *status_out)
{
    const bf_status_t s_in = bf_avoidance_ingest(av, &msgs[k], yaw_rad[k], now_us[k]);
    const bf_status_t s_thr = bf_avoidance_thrust(av, now_us[k], vel_ned ? &vel_ned[3u * k] : 0,
                                                  &thrust_ne_out[2u * k]);
    bf_status_t s_app = BF_OK;
    if (thrust_sp_out != 0) {
        s_app = bf_avoidance_apply(av, &thrust_sp_ned[3u * k], &thrust_sp_out[3u * k]);
    }
    if (distance_out != 0) {
        distance_out[2u * k] = av->report.lowest_distance_m;
        distance_out[2u * k + 1u] = av->report.lowest_distance_filtered_m;
    }
    if (status_out != 0) {
        status_out[3u * k] = s_in;
        status_out[3u * k + 1u] = s_thr;
        status_out[3u * k + 2u] = s_app;
    }
}

bf_status_t bf_avoidance_batch(bf_avoidance_t *av, size_t n, const bf_obstacle_msg_t *msgs,
                               const float *yaw_rad, const uint64_t *now_us,
                               const float *vel_ned, const float *thrust_sp_ned,
                               float *thrust_ne_out, float *thrust_sp_out,
                               float *distance_out, int32_t *status_out)
{
    if (av == 0 || msgs == 0 || yaw_rad == 0 || now_us == 0 || thrust_ne_out == 0) {
        return BF_ERR_NULL;
    }
    if (thrust_sp_out != 0 && thrust_sp_ned == 0) {
        return BF_ERR_NULL;
    }
    for (size_t k = 0; k < n; ++k) {
        bf_batch_cycle(av, k, msgs, yaw_rad, now_us, vel_ned, thrust_sp_ned, thrust_ne_out,
                       thrust_sp_out, distance_out, status_out);
    }
    return BF_OK;
}
