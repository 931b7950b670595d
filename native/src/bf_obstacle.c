/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_obstacle.h"
#include "bambi/bf_math.h"
#if defined(__SSE2__) && !(defined(__ARM_ARCH) && !defined(__ARM_NEON)) && !defined(BF_NO_SIMD)
#include <emmintrin.h>
#endif

/* The per-element helper must be inlined at -Os too, or the 4-lane loop turns into
 * 72 calls. */
#if defined(__GNUC__)
#define BF_ALWAYS_INLINE static inline __attribute__((always_inline, unused))
#else
#define BF_ALWAYS_INLINE static inline
#endif

_Static_assert(BF_OBSTACLE_MAX_ELEMENTS % 4 == 0, "the spec scan runs four lanes");
_Static_assert(sizeof(bf_obstacle_msg_t) == 8 + 2 * BF_OBSTACLE_MAX_ELEMENTS + 4 + 8 + 4,
               "bf_obstacle_msg_t must have no implicit padding (numpy dtype mirrors it)");

/* x != 0 without a float equality (the module builds under -Wfloat-equal); NaN is "zero". */
static int bf_nonzero(float x)
{
    return x > 0.0f || x < 0.0f;
}

/* Bit-exact equality of two floats, for cache keys (no float compare, no NaN surprises). */
static int bf_same_bits(float a, float b)
{
    union { float f; uint32_t u; } ua, ub;
    ua.f = a;
    ub.f = b;
    return ua.u == ub.u;
}

float bf_obstacle_increment_deg(const bf_obstacle_msg_t *msg)
{
    return bf_nonzero(msg->increment_f_deg) ? msg->increment_f_deg : (float)msg->increment_deg;
}

static int bf_frame_supported(uint8_t frame)
{
    return frame == BF_MAV_FRAME_GLOBAL || frame == BF_MAV_FRAME_LOCAL_NED ||
           frame == BF_MAV_FRAME_BODY_FRD;
}

bf_status_t bf_obstacle_check(const bf_obstacle_msg_t *msg, int32_t layout)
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
    if ((!bf_nonzero(inc_f) && msg->increment_deg == 0u) ||
        inc_f > BF_OBSTACLE_MAX_INCREMENT_DEG || inc_f < -BF_OBSTACLE_MAX_INCREMENT_DEG) {
        return BF_ERR_OBSTACLE_INCREMENT;
    }
    if (msg->max_distance_cm == 0u || msg->min_distance_cm > msg->max_distance_cm) {
        return BF_ERR_OBSTACLE_RANGE;
    }
    /* The 2018 patch predates the frame field and ignored it. */
    if (layout == BF_OBSTACLE_LAYOUT_SPEC && !bf_frame_supported(msg->frame)) {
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

int32_t bf_obstacle_table_update(bf_obstacle_table_t *table, const bf_obstacle_msg_t *msg, int32_t layout)
{
    const int spec = layout == BF_OBSTACLE_LAYOUT_SPEC;
    const float inc = spec ? bf_obstacle_increment_deg(msg) : (float)msg->increment_deg;
    const float off = spec ? msg->angle_offset_deg : 0.0f;
    if (table->key_layout == layout && bf_same_bits(table->key_increment_deg, inc) &&
        bf_same_bits(table->key_offset_deg, off)) {
        return 0;
    }
    if (spec) {
        bf_table_fill_spec(table, inc, off);
    } else {
        bf_table_fill_thesis2018(table, inc);
    }
    table->key_layout = layout;
    table->key_increment_deg = inc;
    table->key_offset_deg = off;
    return 1;
}

/* Valid readings are d == 0 (touching) or lo <= d <= hi, tested as one unsigned
 * compare (d - lo) <= span. hi excludes UINT16_MAX (unused) even when
 * max_distance is 65535; an empty range gets lo = UINT32_MAX, which no d matches. */
typedef struct {
    uint32_t lo;
    uint32_t span;
    uint32_t dmax;
    float dmax_f;
    float w_range_f;  /**< R of the weights R/d - 1, cm (spec: <= dmax; eq2018: dmax) */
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
    r.w_range_f = r.dmax_f;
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

BF_ALWAYS_INLINE uint32_t bf_min_u32(uint32_t a, uint32_t b)
{
    return a < b ? a : b;
}

/* The distance map of one element (spec scan): valid readings and, if asked, "no
 * obstacle" readings (above max, not UINT16_MAX) map affinely, the rest to map->far.
 * For both of those d_sel is what the weight uses (max_distance for "no obstacle"). */
BF_ALWAYS_INLINE float bf_scan_map(uint32_t d, uint32_t valid, uint32_t d_sel,
                                   const bf_scan_range_t *r, const bf_obstacle_dist_map_t *map)
{
    const uint32_t clear = (uint32_t)(d > r->dmax) & (uint32_t)(d != BF_OBSTACLE_UNUSED) &
                           (uint32_t)(map->include_clear != 0);
    const float mapped = map->scale_per_cm * (float)d_sel + map->offset;
    return (valid | clear) ? mapped : map->far;
}

/* Two schedules of the same arithmetic. Both compute every w_j = Dmax/d_j - 1 the
 * same way, its summation weight p_j (w_j^2 for spec, w_j for eq2018), and add
 * p_j * dir_j (and p_j) into lane j mod 4 in increasing j, then combine
 * (l0 + l1) + (l2 + l3): the results are bit-identical (the cross-check runs the
 * fused one on Cortex-M against the two-pass one on the host, 0 ULP).
 * - fused, for scalar FPUs (Cortex-M): one pass, everything in registers;
 * - two-pass, for SIMD hosts: an element-wise pass the compiler vectorises
 *   (4 divisions at a time) and a lane-wise accumulation it vectorises too.
 * `square` is a compile-time constant at every call, so each profile gets its own
 * straight-line loop. */
#if defined(__ARM_ARCH) && !defined(__ARM_NEON)
#define BF_SCAN_FUSED 1
#else
#define BF_SCAN_FUSED 0
#endif

#if BF_SCAN_FUSED
/* One element of the fused schedule; returns d_sel for the nearest-reading minimum. */
BF_ALWAYS_INLINE uint32_t bf_scan_element(const bf_obstacle_msg_t *msg, int j,
                                          const bf_obstacle_table_t *t, const bf_scan_range_t *r,
                                          const bf_obstacle_dist_map_t *map, int square,
                                          float *sx, float *sy, float *sw, uint32_t *count,
                                          float *dist_out)
{
    const uint32_t d = msg->distances_cm[j];
    const uint32_t valid = bf_scan_valid(d, r);
    const uint32_t d_sel = bf_scan_select(d, valid, r->dmax);
    const float w_raw = r->w_range_f / (float)d_sel - 1.0f;
    /* the spec weights stop at the range R (below max_distance they would turn negative) */
    const float w = square && !(w_raw > 0.0f) ? 0.0f : w_raw;
    const float pw = square ? w * w : w;
    *sx += pw * t->dir_x[j];
    *sy += pw * t->dir_y[j];
    if (square) {
        *sw += pw;
    }
    *count += valid;
    if (dist_out != 0) {
        dist_out[j] = bf_scan_map(d, valid, d_sel, r, map);
    }
    return d_sel;
}

BF_ALWAYS_INLINE void bf_scan_sums(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *t,
                                   const bf_scan_range_t *r, const bf_obstacle_dist_map_t *map,
                                   int square, bf_obstacle_scan_t *out, float *dist_out)
{
    float x[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float y[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float w[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    uint32_t n0 = r->dmax, n1 = r->dmax, count = 0u;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        const uint32_t c0 = bf_scan_element(msg, j, t, r, map, square, &x[0], &y[0], &w[0], &count, dist_out);
        const uint32_t c1 = bf_scan_element(msg, j + 1, t, r, map, square, &x[1], &y[1], &w[1], &count, dist_out);
        const uint32_t c2 = bf_scan_element(msg, j + 2, t, r, map, square, &x[2], &y[2], &w[2], &count, dist_out);
        const uint32_t c3 = bf_scan_element(msg, j + 3, t, r, map, square, &x[3], &y[3], &w[3], &count, dist_out);
        n0 = bf_min_u32(n0, bf_min_u32(c0, c1));
        n1 = bf_min_u32(n1, bf_min_u32(c2, c3));
    }
    out->sum_x = (x[0] + x[1]) + (x[2] + x[3]);
    out->sum_y = (y[0] + y[1]) + (y[2] + y[3]);
    out->weight_sum = square ? (w[0] + w[1]) + (w[2] + w[3]) : 0.0f;
    const uint32_t nearest_cm = bf_min_u32(n0, n1); /* a variable: -Wbad-function-cast (PX4) */
    out->nearest_cm = (float)nearest_cm;
    out->valid_count = count;
}
#define BF_SCAN_SUMS bf_scan_sums
#else
#if defined(__SSE2__) && !defined(BF_NO_SIMD)
/* One pass, four elements per step in SSE2 (the x86-64 baseline): the vector lanes are the
 * four accumulation lanes (element j in lane j mod 4), and every operation is the scalar
 * code's IEEE single operation, in the same order, so the bits are the same. `square` and
 * the map are compile-time constants at each call. */
BF_ALWAYS_INLINE void bf_scan_sums_sse2(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *t,
                                        const bf_scan_range_t *r, const bf_obstacle_dist_map_t *map,
                                        int square, bf_obstacle_scan_t *out, float *dist_out)
{
    const __m128i zero = _mm_setzero_si128();
    const __m128i lo = _mm_set1_epi32((int32_t)r->lo);
    const __m128i span = _mm_set1_epi32((int32_t)r->span);
    const __m128i dmax_i = _mm_set1_epi32((int32_t)r->dmax);
    const __m128 dmax_f = _mm_set1_ps(r->dmax_f);
    const __m128 w_range = _mm_set1_ps(r->w_range_f);
    const __m128 one = _mm_set1_ps(1.0f);
    __m128i clear_ok = zero;
    __m128 scale = _mm_setzero_ps(), offset = _mm_setzero_ps(), far = _mm_setzero_ps();
    if (dist_out != 0) {
        clear_ok = _mm_set1_epi32(map->include_clear ? -1 : 0);
        scale = _mm_set1_ps(map->scale_per_cm);
        offset = _mm_set1_ps(map->offset);
        far = _mm_set1_ps(map->far);
    }
    const __m128i unused = _mm_set1_epi32((int32_t)BF_OBSTACLE_UNUSED);
    __m128 nearest = dmax_f, sx = _mm_setzero_ps(), sy = _mm_setzero_ps(), sw = _mm_setzero_ps();
    __m128i count = zero;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        const __m128i d = _mm_unpacklo_epi16(
            _mm_loadl_epi64((const __m128i *)(const void *)&msg->distances_cm[j]), zero);
        /* (d - lo) in [0, span], signed: d and lo are below 2^16, an empty range has lo = -1 */
        const __m128i dl = _mm_sub_epi32(d, lo);
        const __m128i outside = _mm_or_si128(_mm_cmpgt_epi32(zero, dl), _mm_cmpgt_epi32(dl, span));
        const __m128i touching = _mm_cmpeq_epi32(d, zero);
        const __m128i valid = _mm_or_si128(_mm_cmpeq_epi32(outside, zero), touching);
        /* touching counts as 1 cm (d - (-1)), invalid as max_distance (weight 0) */
        const __m128i d_sel = _mm_or_si128(_mm_and_si128(valid, _mm_sub_epi32(d, touching)),
                                           _mm_andnot_si128(valid, dmax_i));
        const __m128 df = _mm_cvtepi32_ps(d_sel);
        const __m128 w_raw = _mm_sub_ps(_mm_div_ps(w_range, df), one);
        /* the spec weights stop at the range R (0 where R/d - 1 is not positive) */
        const __m128 w = square ? _mm_and_ps(w_raw, _mm_cmpgt_ps(w_raw, _mm_setzero_ps())) : w_raw;
        const __m128 pw = square ? _mm_mul_ps(w, w) : w;
        sx = _mm_add_ps(sx, _mm_mul_ps(pw, _mm_loadu_ps(&t->dir_x[j])));
        sy = _mm_add_ps(sy, _mm_mul_ps(pw, _mm_loadu_ps(&t->dir_y[j])));
        if (square) {
            sw = _mm_add_ps(sw, pw);
        }
        nearest = _mm_min_ps(nearest, df);
        count = _mm_sub_epi32(count, valid);
        if (dist_out != 0) {
            const __m128i clear = _mm_and_si128(
                _mm_andnot_si128(_mm_cmpeq_epi32(d, unused), _mm_cmpgt_epi32(d, dmax_i)), clear_ok);
            const __m128 use = _mm_castsi128_ps(_mm_or_si128(valid, clear));
            const __m128 mapped = _mm_add_ps(_mm_mul_ps(scale, df), offset);
            _mm_storeu_ps(&dist_out[j], _mm_or_ps(_mm_and_ps(use, mapped), _mm_andnot_ps(use, far)));
        }
    }
    float x[4], y[4], wsum[4], n4[4];
    uint32_t c4[4];
    _mm_storeu_ps(x, sx);
    _mm_storeu_ps(y, sy);
    _mm_storeu_ps(wsum, sw);
    _mm_storeu_ps(n4, nearest);
    _mm_storeu_si128((__m128i *)(void *)c4, count);
    out->sum_x = (x[0] + x[1]) + (x[2] + x[3]);
    out->sum_y = (y[0] + y[1]) + (y[2] + y[3]);
    out->weight_sum = square ? (wsum[0] + wsum[1]) + (wsum[2] + wsum[3]) : 0.0f;
    const float n01 = n4[0] < n4[1] ? n4[0] : n4[1];
    const float n23 = n4[2] < n4[3] ? n4[2] : n4[3];
    out->nearest_cm = n01 < n23 ? n01 : n23;
    out->valid_count = (c4[0] + c4[1]) + (c4[2] + c4[3]);
}
#define BF_SCAN_SUMS bf_scan_sums_sse2
#else
/* Two passes for other SIMD hosts: an element-wise pass the compiler vectorises and a
 * lane-wise accumulation it vectorises too. */
static void bf_scan_elements(const bf_obstacle_msg_t *msg, const bf_scan_range_t *r,
                             const bf_obstacle_dist_map_t *map, int square, float *p,
                             float *dist_out, uint32_t *nearest_out, uint32_t *count_out)
{
    uint32_t nearest = r->dmax, count = 0u;
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        const uint32_t d = msg->distances_cm[j];
        const uint32_t valid = bf_scan_valid(d, r);
        const uint32_t d_sel = bf_scan_select(d, valid, r->dmax);
        const float w_raw = r->w_range_f / (float)d_sel - 1.0f;
        const float w = square && !(w_raw > 0.0f) ? 0.0f : w_raw;
        p[j] = square ? w * w : w;
        nearest = bf_min_u32(nearest, d_sel);
        count += valid;
        if (dist_out != 0) {
            dist_out[j] = bf_scan_map(d, valid, d_sel, r, map);
        }
    }
    *nearest_out = nearest;
    *count_out = count;
}

BF_ALWAYS_INLINE void bf_scan_sums(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *t,
                                   const bf_scan_range_t *r, const bf_obstacle_dist_map_t *map,
                                   int square, bf_obstacle_scan_t *out, float *dist_out)
{
    float p[BF_OBSTACLE_MAX_ELEMENTS];
    uint32_t nearest, count;
    bf_scan_elements(msg, r, map, square, p, dist_out, &nearest, &count);
    float x[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float y[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float w[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; j += 4) {
        for (int k = 0; k < 4; ++k) {
            x[k] += p[j + k] * t->dir_x[j + k];
            y[k] += p[j + k] * t->dir_y[j + k];
            w[k] += p[j + k];
        }
    }
    out->sum_x = (x[0] + x[1]) + (x[2] + x[3]);
    out->sum_y = (y[0] + y[1]) + (y[2] + y[3]);
    out->weight_sum = square ? (w[0] + w[1]) + (w[2] + w[3]) : 0.0f;
    out->nearest_cm = (float)nearest;
    out->valid_count = count;
}
#define BF_SCAN_SUMS bf_scan_sums
#endif
#endif

void bf_obstacle_scan_spec(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                           float range_cm, const bf_obstacle_dist_map_t *map,
                           bf_obstacle_scan_t *scan_out, float *dist_out)
{
    bf_scan_range_t r = bf_scan_range(msg);
    if (range_cm > 0.0f && range_cm < r.dmax_f) {
        r.w_range_f = range_cm;
    }
    /* two calls, so that each inlined loop knows at compile time whether it maps */
    if (map != 0 && dist_out != 0) {
        BF_SCAN_SUMS(msg, table, &r, map, 1, scan_out, dist_out);
    } else {
        BF_SCAN_SUMS(msg, table, &r, 0, 1, scan_out, 0);
    }
}

void bf_obstacle_scan_eq2018(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                             bf_obstacle_scan_t *scan_out)
{
    const bf_scan_range_t r = bf_scan_range(msg);
    BF_SCAN_SUMS(msg, table, &r, 0, 0, scan_out, 0);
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
    scan_out->weight_sum = 0.0f;
    scan_out->nearest_cm = (float)nearest;
    scan_out->valid_count = count;
}
