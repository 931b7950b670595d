/* SPDX-License-Identifier: BSD-3-Clause */
#include "bambi/bf_lpf.h"
#include "bambi/bf_math.h"

bf_status_t bf_lpf_check(float sample_rate_hz, float cutoff_hz)
{
    if (!bf_math_isfinite(sample_rate_hz) || !bf_math_isfinite(cutoff_hz)) {
        return BF_ERR_CONFIG_FILTER;
    }
    if (!(sample_rate_hz > 0.0f) || cutoff_hz < 0.0f) {
        return BF_ERR_CONFIG_FILTER;
    }
    /* At or above Nyquist tan() of the prewarped frequency aliases: the
     * original passed 5 Hz / 1e7 Hz and got an arbitrary filter. */
    if (!(cutoff_hz < 0.5f * sample_rate_hz)) {
        return BF_ERR_CONFIG_FILTER;
    }
    return BF_OK;
}

bf_status_t bf_lpf_init(bf_lpf_t *lpf, float sample_rate_hz, float cutoff_hz)
{
    if (lpf == 0) {
        return BF_ERR_NULL;
    }
    const bf_status_t st = bf_lpf_check(sample_rate_hz, cutoff_hz);
    if (st != BF_OK) {
        return st;
    }
    lpf->delay1 = 0.0f;
    lpf->delay2 = 0.0f;
    lpf->initialised = 0u;
    lpf->enabled = cutoff_hz > 0.0f ? 1u : 0u;
    if (!lpf->enabled) {
        lpf->b0 = 1.0f;
        lpf->b1 = lpf->b2 = lpf->a1 = lpf->a2 = 0.0f;
        return BF_OK;
    }
    float s, c;
    bf_math_sincos_rad(BF_PI_F * cutoff_hz / sample_rate_hz, &s, &c);
    const float ohm = s / c;
    const float k = 1.41421356237310f * ohm; /* 2 cos(pi/4) ohm */
    const float den = 1.0f + k + ohm * ohm;
    lpf->b0 = ohm * ohm / den;
    lpf->b1 = 2.0f * lpf->b0;
    lpf->b2 = lpf->b0;
    lpf->a1 = 2.0f * (ohm * ohm - 1.0f) / den;
    lpf->a2 = (1.0f - k + ohm * ohm) / den;
    return BF_OK;
}

float bf_lpf_apply(bf_lpf_t *lpf, float sample)
{
    if (!lpf->enabled) {
        return sample;
    }
    if (!lpf->initialised) {
        /* Steady state of the recursion at `sample` (w = x - a1 w - a2 w), so the
         * first output equals the first input instead of ramping up from 0. */
        const float w = sample / (1.0f + lpf->a1 + lpf->a2);
        lpf->delay1 = w;
        lpf->delay2 = w;
        lpf->initialised = 1u;
    }
    const float w0 = sample - lpf->delay1 * lpf->a1 - lpf->delay2 * lpf->a2;
    const float out = w0 * lpf->b0 + lpf->delay1 * lpf->b1 + lpf->delay2 * lpf->b2;
    lpf->delay2 = lpf->delay1;
    lpf->delay1 = w0;
    return out;
}
