/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_obstacle.h"
#include "bambi/bf_math.h"

/* The per-element helper must be inlined at -Os too, or the 4-lane loop turns into
 * 72 calls. */
#if defined(__GNUC__)
#define BF_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define BF_ALWAYS_INLINE static inline
#endif

_Static_assert(BF_OBSTACLE_MAX_ELEMENTS % 4 == 0, "the spec scan runs four lanes");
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

/* Valid readings are d == 0 (touching) or lo <= d <= hi, tested as one unsigned
 * compare (d - lo) <= span. hi excludes UINT16_MAX (unused) even when
 * max_distance is 65535; an empty range gets lo = UINT32_MAX, which no d matches. */
typedef struct {
    uint32_t lo;
    uint32_t span;
    uint32_t dmax;
    float dmax_f;
} bf_scan_range_t;

static bf_scan_range_t bf_scan_range(const bf_obstacle_msg_t *msg)
{
    const uint32_t dmax = msg->max_distance_cm;
    const uint32_t hi = dmax < BF_OBSTACLE_UNUSED ? dmax : BF_OBSTACLE_UNUSED - 1u;
    const uint32_t lo = msg->min_distance_cm;
    bf_scan_range_t r;
    r.lo = lo <= hi ? lo : 0xFFFFFFFFu;
    r.span = lo <= hi ? hi - lo : 0u;
    r.dmax = dmax;
    r.dmax_f = (float)dmax;
    return r;
}

/* 1 for a valid reading: touching (0) or inside [lo, lo + span]. */
BF_ALWAYS_INLINE uint32_t bf_scan_valid(uint32_t d, const bf_scan_range_t *r)
{
    return (uint32_t)(d - r->lo <= r->span) | (uint32_t)(d == 0u);
}

/* The reading the weight is computed from. An invalid reading is replaced by
 * max_distance, whose weight Dmax/Dmax - 1 is exactly 0 and which is the
 * nearest-distance fallback anyway, so no branch and no float select is needed.
 * A touching reading (0) counts as the closest resolvable distance, 1 cm. */
BF_ALWAYS_INLINE uint32_t bf_scan_select(uint32_t d, uint32_t valid, uint32_t dmax)
{
    const uint32_t keep = 0u - valid; /* all ones for a valid reading */
    return ((d | (uint32_t)(d == 0u)) & keep) | (dmax & ~keep);
}

/* Two schedules of the same arithmetic. Both compute every w_j = Dmax/d_j - 1 the
 * same way and add w_j * dir_j into lane j mod 4 in increasing j, then combine
 * (l0 + l1) + (l2 + l3): the results are bit-identical (the cross-check runs the
 * fused one on Cortex-M against the two-pass one on the host, 0 ULP).
 * - fused, for scalar FPUs (Cortex-M): one pass, everything in registers;
 * - two-pass, for SIMD hosts: an element-wise pass the compiler vectorises
 *   (4 divisions at a time) and a lane-wise accumulation it vectorises too. */
#if defined(__ARM_ARCH) && !defined(__ARM_NEON)
#define BF_SCAN_FUSED 1
#else
#define BF_SCAN_FUSED 0
#endif

#if BF_SCAN_FUSED
/* One element of the fused schedule. */
BF_ALWAYS_INLINE uint32_t bf_scan_element(uint32_t d, const bf_scan_range_t *r, float dir_x,
                                          float dir_y, float *sx, float *sy, uint32_t *count)
{
    const uint32_t valid = bf_scan_valid(d, r);
    const uint32_t d_sel = bf_scan_select(d, valid, r->dmax);
    const float w = r->dmax_f / (float)d_sel - 1.0f;
    *sx += w * dir_x;
    *sy += w * dir_y;
    *count += valid;
    return d_sel;
}
#endif

BF_ALWAYS_INLINE uint32_t bf_min_u32(uint32_t a, uint32_t b)
{
    return a < b ? a : b;
}

/* The sums run in four lanes (element j into lane j mod 4), combined as
 * (l0 + l1) + (l2 + l3). With one accumulator the 72 dependent float additions
 * are the critical path; four lanes cut it by four on a superscalar core and
 * cost nothing on a Cortex-M (plain scalar registers). The order is fixed by
 * the source, so every target still rounds identically. */
#if BF_SCAN_FUSED
static void bf_scan_spec_sums(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                              const bf_scan_range_t *r, bf_obstacle_scan_t *scan_out)
{
    const uint16_t *d = msg->distances_cm;
    const float *cx = table->dir_x;
    const float *cy = table->dir_y;
    float x0 = 0.0f, x1 = 0.0f, x2 = 0.0f, x3 = 0.0f;
    float y0 = 0.0f, y1 = 0.0f, y2 = 0.0f, y3 = 0.0f;
    uint32_t n0 = r->dmax, n1 = r->dmax, count = 0u;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        const uint32_t c0 = bf_scan_element(d[j], r, cx[j], cy[j], &x0, &y0, &count);
        const uint32_t c1 = bf_scan_element(d[j + 1], r, cx[j + 1], cy[j + 1], &x1, &y1, &count);
        const uint32_t c2 = bf_scan_element(d[j + 2], r, cx[j + 2], cy[j + 2], &x2, &y2, &count);
        const uint32_t c3 = bf_scan_element(d[j + 3], r, cx[j + 3], cy[j + 3], &x3, &y3, &count);
        n0 = bf_min_u32(n0, bf_min_u32(c0, c1));
        n1 = bf_min_u32(n1, bf_min_u32(c2, c3));
    }
    scan_out->sum_x = (x0 + x1) + (x2 + x3);
    scan_out->sum_y = (y0 + y1) + (y2 + y3);
    scan_out->nearest_cm = (float)bf_min_u32(n0, n1);
    scan_out->valid_count = count;
}
#else
static void bf_scan_spec_sums(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                              const bf_scan_range_t *r, bf_obstacle_scan_t *scan_out)
{
    float w[BF_OBSTACLE_MAX_ELEMENTS];
    uint32_t nearest = r->dmax, count = 0u;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        const uint32_t d = msg->distances_cm[j];
        const uint32_t valid = bf_scan_valid(d, r);
        const uint32_t d_sel = bf_scan_select(d, valid, r->dmax);
        w[j] = r->dmax_f / (float)d_sel - 1.0f;
        nearest = bf_min_u32(nearest, d_sel);
        count += valid;
    }
    float x[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float y[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        for (int k = 0; k < 4; ++k) {
            x[k] += w[j + k] * table->dir_x[j + k];
            y[k] += w[j + k] * table->dir_y[j + k];
        }
    }
    scan_out->sum_x = (x[0] + x[1]) + (x[2] + x[3]);
    scan_out->sum_y = (y[0] + y[1]) + (y[2] + y[3]);
    scan_out->nearest_cm = (float)nearest;
    scan_out->valid_count = count;
}
#endif

void bf_obstacle_scan_spec(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                           bf_obstacle_scan_t *scan_out)
{
    const bf_scan_range_t r = bf_scan_range(msg);
    bf_scan_spec_sums(msg, table, &r, scan_out);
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
