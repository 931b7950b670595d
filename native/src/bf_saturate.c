/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_saturate.h"
#include "bambi/bf_math.h"

bf_status_t bf_saturate_apply(const float thrust_sp_ned[3], const float avoid_ne[2],
                              float tan_tilt_max, float thr_max, float out_ned[3])
{
    if (thrust_sp_ned == 0 || avoid_ne == 0 || out_ned == 0) {
        return BF_ERR_NULL;
    }
    for (int i = 0; i < 3; ++i) {
        /* The bound keeps every square below float overflow, so no inf * 0
         * can turn into NaN further down. */
        const float t = thrust_sp_ned[i];
        if (!bf_math_isfinite(t) || t > BF_SATURATE_MAX_INPUT || t < -BF_SATURATE_MAX_INPUT) {
            return BF_ERR_APPLY_NOT_FINITE;
        }
    }
    const float tz = thrust_sp_ned[2];
    float n = thrust_sp_ned[0] + avoid_ne[0];
    float e = thrust_sp_ned[1] + avoid_ne[1];
    const float abs_tz = tz < 0.0f ? -tz : tz;
    const float vertical_room = thr_max * thr_max - tz * tz;
    const float lim_thr = vertical_room > 0.0f ? bf_math_sqrt(vertical_room) : 0.0f;
    const float lim_tilt = abs_tz * tan_tilt_max;
    const float limit = lim_tilt < lim_thr ? lim_tilt : lim_thr;
    const float norm = bf_math_sqrt(n * n + e * e);
    bf_status_t st = BF_OK;
    if (norm > limit) {
        /* norm > limit >= 0, so norm > 0: the division is safe. */
        const float scale = limit / norm;
        n *= scale;
        e *= scale;
        st = BF_INFO_SATURATED;
    }
    out_ned[0] = n;
    out_ned[1] = e;
    out_ned[2] = tz;
    return st;
}
