/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_math.h
 * @brief Deterministic float32 helpers.
 *
 * Only + - * / and sqrtf are used, so results are bit-identical wherever the
 * compiler keeps IEEE single precision without contraction (-ffp-contract=off):
 * x86-64, Cortex-M4F, Cortex-M7. libm's sinf/cosf/atan2f differ between glibc
 * and newlib, which is why they are not used anywhere in the module.
 */
#ifndef BAMBI_BF_MATH_H
#define BAMBI_BF_MATH_H

#include <stdint.h>

#define BF_PI_F 3.14159265358979f
#define BF_DEG_TO_RAD_F 0.0174532925199433f
#define BF_MATH_MAX_ANGLE 1.0e7f /**< larger |angle| arguments are clamped (callers validate) */

/** sin and cos of an angle in degrees (|angle_deg| <= 1e7; max error ~1 ulp near |x| < 1e4). */
void bf_math_sincos_deg(float angle_deg, float *sin_out, float *cos_out);

/** sin and cos of an angle in radians (|angle_rad| <= 1e7). */
void bf_math_sincos_rad(float angle_rad, float *sin_out, float *cos_out);

/** atan2(y, x) in radians, [-pi, pi]; atan2(0, 0) = 0. Max error ~2e-7 rad. */
float bf_math_atan2(float y, float x);

/** 1 if x is neither NaN nor +-inf, else 0 (no libm, safe under -ffinite-math off). */
int bf_math_isfinite(float x);

/** sqrt, correctly rounded (maps to vsqrt.f32 / sqrtss). */
float bf_math_sqrt(float x);

#endif /* BAMBI_BF_MATH_H */
