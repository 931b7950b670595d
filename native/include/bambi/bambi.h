/* SPDX-License-Identifier: BSD-3-Clause */
/** @file bambi.h @brief Umbrella header of the bambi_fw avoidance module. */
#ifndef BAMBI_BAMBI_H
#define BAMBI_BAMBI_H

#include "bambi/bf_status.h"
#include "bambi/bf_math.h"
#include "bambi/bf_lpf.h"
#include "bambi/bf_obstacle.h"
#include "bambi/bf_saturate.h"
#include "bambi/bf_avoidance.h"
#include "bambi/bf_frame.h"

#endif /* BAMBI_BAMBI_H */
