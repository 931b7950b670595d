/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_obstacle.h
 * @brief MAVLink OBSTACLE_DISTANCE (#330) as the module sees it, and the pure
 *        scan math: element bearings, validity, weights, nearest reading.
 *
 * Angle convention (spec profile): element j is centred at the bearing
 *   b_j = angle_offset_deg + j * inc_deg,  inc_deg = increment_f_deg if != 0 else increment_deg,
 * clockwise positive seen from above, 0 = north for MAV_FRAME_GLOBAL / LOCAL_NED,
 * 0 = body forward for MAV_FRAME_BODY_FRD. A negative increment_f runs counter-clockwise.
 *
 * Distances (cm): UINT16_MAX = unknown/unused; max_distance + 1 (anything above
 * max_distance) = no obstacle; 0 = touching (valid); other readings below
 * min_distance are ignored. Valid readings are d == 0 or min <= d <= max.
 */
#ifndef BAMBI_BF_OBSTACLE_H
#define BAMBI_BF_OBSTACLE_H

#include <stdint.h>
#include "bambi/bf_status.h"

#define BF_OBSTACLE_MAX_ELEMENTS 72
#define BF_OBSTACLE_UNUSED 65535u
#define BF_MAV_FRAME_GLOBAL 0
#define BF_MAV_FRAME_LOCAL_NED 1
#define BF_MAV_FRAME_BODY_FRD 12
#define BF_OBSTACLE_MAX_INCREMENT_DEG 360.0f
#define BF_OBSTACLE_MAX_OFFSET_DEG 1.0e6f

/** How the message is read: the MAVLink spec (spec and eq2018 profiles) or the 2018 patch. */
#define BF_OBSTACLE_LAYOUT_SPEC 0
#define BF_OBSTACLE_LAYOUT_THESIS2018 1

/** One decoded OBSTACLE_DISTANCE, every field including the MAVLink 2 extensions. */
typedef struct {
    uint64_t time_usec;                               /**< sender timestamp, us (not used for timing) */
    uint16_t distances_cm[BF_OBSTACLE_MAX_ELEMENTS];  /**< cm, see file comment for sentinels */
    uint16_t min_distance_cm;                         /**< cm */
    uint16_t max_distance_cm;                         /**< cm */
    float increment_f_deg;                            /**< deg, overrides increment_deg when != 0 */
    float angle_offset_deg;                           /**< deg, bearing of element 0, clockwise */
    uint8_t sensor_type;                              /**< MAV_DISTANCE_SENSOR */
    uint8_t increment_deg;                            /**< deg, element width, clockwise */
    uint8_t frame;                                    /**< MAV_FRAME: 0, 1 or 12 */
    uint8_t reserved;                                 /**< keeps the struct free of implicit padding */
} bf_obstacle_msg_t;

/** Element unit vectors in the message frame (N/E or forward/right components). */
typedef struct {
    float dir_x[BF_OBSTACLE_MAX_ELEMENTS]; /**< north (world frames) or forward (FRD) */
    float dir_y[BF_OBSTACLE_MAX_ELEMENTS]; /**< east (world frames) or right (FRD) */
    float key_increment_deg;               /**< inputs the table was built for */
    float key_offset_deg;
    int32_t key_layout;                    /**< BF_OBSTACLE_LAYOUT_*, -1: table empty */
} bf_obstacle_table_t;

/** Weighted summary of one scan, in the message frame. */
typedef struct {
    float sum_x;             /**< sum of p_j * dir_x[j] (spec: p_j = w_j^2; eq2018: p_j = w_j) */
    float sum_y;             /**< sum of p_j * dir_y[j] */
    float weight_sum;        /**< sum of p_j (spec; 0 in eq2018 / thesis2018) */
    float nearest_cm;        /**< nearest valid reading (touching counted as 1 cm); max_distance if none */
    uint32_t valid_count;    /**< number of valid elements */
} bf_obstacle_scan_t;

/**
 * Affine map of each element's distance, written per element by the spec scan:
 *   out_j = scale_per_cm * d_j + offset   for a valid reading d_j (cm, touching = 1 cm),
 *                                         and for "no obstacle" readings (> max_distance,
 *                                         != UINT16_MAX) at d_j = max_distance if include_clear,
 *   out_j = far                           otherwise (unknown, ignored, or clear not included).
 */
typedef struct {
    float scale_per_cm;
    float offset;
    float far;
    int32_t include_clear;   /**< 1: "no obstacle" readings map at max_distance */
} bf_obstacle_dist_map_t;

/**
 * Check the message fields for the given layout (BF_OBSTACLE_LAYOUT_*; the 2018 patch
 * ignored the frame field).
 * @return BF_OK or BF_ERR_OBSTACLE_* naming the first failed check.
 */
bf_status_t bf_obstacle_check(const bf_obstacle_msg_t *msg, int32_t layout);

/** Increment the spec profile uses, deg (increment_f if non-zero, else increment). */
float bf_obstacle_increment_deg(const bf_obstacle_msg_t *msg);

/** (Re)build the element direction table if the increment/offset/layout changed.
 *  @return 1 if it was rebuilt, 0 if it was kept */
int32_t bf_obstacle_table_update(bf_obstacle_table_t *table, const bf_obstacle_msg_t *msg, int32_t layout);

/**
 * Spec-profile scan: w_j = max(0, R/d_j - 1) for every valid element (eq. 3.12 with the
 * weight range R = range_cm, at most max_distance; 0 = max_distance), summed with the
 * weights w_j^2 (sum_x, sum_y, weight_sum), plus the element distances through *map into
 * dist_out[BF_OBSTACLE_MAX_ELEMENTS] (may be NULL).
 * Every element is visited (no early exit, no data-dependent branch). The sums run in
 * four lanes (element j into lane j mod 4) combined as (l0 + l1) + (l2 + l3); that
 * order is part of the definition, so every target rounds identically.
 */
void bf_obstacle_scan_spec(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                           float range_cm, const bf_obstacle_dist_map_t *map,
                           bf_obstacle_scan_t *scan_out, float *dist_out);

/**
 * eq2018 scan (the thesis's equations as printed): the same elements and weights, summed
 * with the weights w_j themselves (eq. 3.11); weight_sum is 0. Same lane order.
 */
void bf_obstacle_scan_eq2018(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                             bf_obstacle_scan_t *scan_out);

/**
 * thesis2018 replay scan (the original PX4 patch, bugs included): stops at the
 * first UINT16_MAX, valid iff min < d < max, integer-division weight
 * floor(max/d) - 1, element i at i * increment counter-clockwise from body rear.
 */
void bf_obstacle_scan_thesis2018(const bf_obstacle_msg_t *msg, const bf_obstacle_table_t *table,
                                 bf_obstacle_scan_t *scan_out);

#endif /* BAMBI_BF_OBSTACLE_H */
