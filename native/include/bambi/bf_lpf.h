/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_lpf.h
 * @brief Second-order Butterworth low-pass filter (bilinear transform, direct form II),
 *        the same structure as PX4's math::LowPassFilter2p.
 */
#ifndef BAMBI_BF_LPF_H
#define BAMBI_BF_LPF_H

#include <stdint.h>
#include "bambi/bf_status.h"

typedef struct {
    float b0, b1, b2; /**< numerator coefficients */
    float a1, a2;     /**< denominator coefficients (a0 = 1) */
    float delay1, delay2;
    uint8_t enabled;     /**< 0: pass-through (cutoff 0) */
    uint8_t initialised; /**< 0 until the first sample has set the state */
} bf_lpf_t;

/**
 * Design the filter.
 * @param sample_rate_hz rate at which bf_lpf_apply is called, > 0
 * @param cutoff_hz      -3 dB cutoff, 0 disables the filter, must be < sample_rate_hz / 2
 * @return BF_OK, or BF_ERR_CONFIG_FILTER (filter left untouched)
 */
bf_status_t bf_lpf_init(bf_lpf_t *lpf, float sample_rate_hz, float cutoff_hz);

/** Check the parameters bf_lpf_init would accept, without touching any filter. */
bf_status_t bf_lpf_check(float sample_rate_hz, float cutoff_hz);

/**
 * Filter one sample. The first sample after init initialises the state to a
 * steady state at that value (not at 0), so the output starts at the input.
 */
float bf_lpf_apply(bf_lpf_t *lpf, float sample);

#endif /* BAMBI_BF_LPF_H */
