/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_obstacle.h"
#include "bambi/bf_math.h"

_Static_assert(sizeof(bf_obstacle_msg_t) == 8 + 2 * BF_OBSTACLE_MAX_ELEMENTS + 4 + 8 + 4,
               "bf_obstacle_msg_t must have no implicit padding (numpy dtype mirrors it)");

float bf_obstacle_increment_deg(const bf_obstacle_msg_t *msg)
{
    return msg->increment_f_deg != 0.0f ? msg->increment_f_deg : (float)msg->increment_deg;
}

static int bf_frame_supported(uint8_t frame)
{
    return frame == BF_MAV_FRAME_GLOBAL || frame == BF_MAV_FRAME_LOCAL_NED ||
           frame == BF_MAV_FRAME_BODY_FRD;
}

bf_status_t bf_obstacle_check(const bf_obstacle_msg_t *msg, int32_t profile)
{
    if (msg == 0) {
        return BF_ERR_NULL;
    }
    const float inc_f = msg->increment_f_deg;
    const float off = msg->angle_offset_deg;
    if (!bf_math_isfinite(inc_f) || !bf_math_isfinite(off) ||
        off > BF_OBSTACLE_MAX_OFFSET_DEG || off < -BF_OBSTACLE_MAX_OFFSET_DEG) {
        return BF_ERR_OBSTACLE_ANGLE;
    }
    if ((inc_f == 0.0f && msg->increment_deg == 0u) ||
        inc_f > BF_OBSTACLE_MAX_INCREMENT_DEG || inc_f < -BF_OBSTACLE_MAX_INCREMENT_DEG) {
        return BF_ERR_OBSTACLE_INCREMENT;
    }
    if (msg->max_distance_cm == 0u || msg->min_distance_cm > msg->max_distance_cm) {
        return BF_ERR_OBSTACLE_RANGE;
    }
    /* The 2018 patch predates the frame field and ignored it. */
    if (profile == 0 && !bf_frame_supported(msg->frame)) {
        return BF_ERR_OBSTACLE_FRAME;
    }
    return BF_OK;
}

static void bf_table_fill_spec(bf_obstacle_table_t *t, float inc_deg, float off_deg)
{
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        float s, c;
        bf_math_sincos_deg(off_deg + (float)j * inc_deg, &s, &c);
        t->dir_x[j] = c;
        t->dir_y[j] = s;
    }
}

static void bf_table_fill_thesis2018(bf_obstacle_table_t *t, float inc_deg)
{
    /* The patch summed (-cos(i*inc), +sin(i*inc)) as (forward, right): index 0
     * is the body rear and the index grows counter-clockwise. */
    const float width_rad = inc_deg * BF_DEG_TO_RAD_F;
    for (int i = 0; i < BF_OBSTACLE_MAX_ELEMENTS; ++i) {
        float s, c;
        bf_math_sincos_rad(width_rad * (float)i, &s, &c);
        t->dir_x[i] = -c;
        t->dir_y[i] = s;
    }
}

void bf_obstacle_table_update(bf_obstacle_table_t *table, const bf_obstacle_msg_t *msg, int32_t profile)
{
    const float inc = profile == 0 ? bf_obstacle_increment_deg(msg) : (float)msg->increment_deg;
    const float off = profile == 0 ? msg->angle_offset_deg : 0.0f;
    if (table->key_profile == profile && table->key_increment_deg == inc &&
        table->key_offset_deg == off) {
        return;
    }
    if (profile == 0) {
        bf_table_fill_spec(table, inc, off);
    } else {
        bf_table_fill_thesis2018(table, inc);
    }
    table->key_profile = profile;
    table->key_increment_deg = inc;
    table->key_offset_deg = off;
}

void bf_obstacle_scan_spec(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                           bf_obstacle_scan_t *scan_out)
{
    const uint32_t dmin = msg->min_distance_cm;
    const uint32_t dmax = msg->max_distance_cm;
    const float dmax_f = (float)dmax;
    float sx = 0.0f, sy = 0.0f, nearest = dmax_f;
    uint32_t count = 0u;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        const uint32_t d = msg->distances_cm[j];
        /* d <= dmax also rejects UINT16_MAX because dmax < 65535 is not
         * guaranteed: test the sentinel explicitly. */
        const uint32_t valid = (uint32_t)(d != BF_OBSTACLE_UNUSED) & (uint32_t)(d <= dmax) &
                               ((uint32_t)(d >= dmin) | (uint32_t)(d == 0u));
        /* A touching reading (0) counts as the closest resolvable distance. */
        const float d_eff = d == 0u ? 1.0f : (float)d;
        const float w = valid ? dmax_f / d_eff - 1.0f : 0.0f;
        sx += w * table->dir_x[j];
        sy += w * table->dir_y[j];
        nearest = (valid && d_eff < nearest) ? d_eff : nearest;
        count += valid;
    }
    scan_out->sum_x = sx;
    scan_out->sum_y = sy;
    scan_out->nearest_cm = nearest;
    scan_out->valid_count = count;
}

void bf_obstacle_scan_thesis2018(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                                 bf_obstacle_scan_t *scan_out)
{
    const uint32_t dmin = msg->min_distance_cm;
    const uint32_t dmax = msg->max_distance_cm;
    float sx = 0.0f, sy = 0.0f;
    uint32_t nearest = dmax, count = 0u;
    for (int i = 0; i < BF_OBSTACLE_MAX_ELEMENTS; ++i) {
        const uint32_t d = msg->distances_cm[i];
        if (d == BF_OBSTACLE_UNUSED) {
            break;
        }
        if (d <= dmin || d >= dmax) {
            continue;
        }
        /* uint16 / uint16 in the original: integer division, on purpose here. */
        const float w = (float)((int32_t)(dmax / d) - 1);
        sx += w * table->dir_x[i];
        sy += w * table->dir_y[i];
        nearest = d < nearest ? d : nearest;
        ++count;
    }
    scan_out->sum_x = sx;
    scan_out->sum_y = sy;
    scan_out->nearest_cm = (float)nearest;
    scan_out->valid_count = count;
}
