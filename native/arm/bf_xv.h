/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * @file bf_xv.h
 * @brief Cross-check vector file format, shared by the bare-metal runner and
 *        the host build of the same runner (bambi_fw/cross/vectors.py mirrors it).
 *
 * Little-endian, fixed-size records, no implicit padding:
 *   input:  bf_xv_header_t, then per sequence one bf_xv_seq_t followed by
 *           seq.n_cycles bf_xv_cycle_t.
 *   output: bf_xv_header_t (the input's, copied), one bf_xv_out_t per cycle,
 *           then one bf_xv_stats_t.
 * A sequence is one module lifetime: bf_avoidance_init(cfg), then per cycle
 * ingest at now_us (unless BF_XV_OPT_NO_INGEST) -> thrust and apply at
 * now_us + thrust_dt_us -> get_report.
 *
 * Version 2: the braking layer's configuration and report fields, the thrust time
 * offset, and timing statistics per profile (3), call (ingest / thrust / apply) and
 * whether the braking layer acted.
 */
#ifndef BAMBI_BF_XV_H
#define BAMBI_BF_XV_H

#include <stdint.h>
#include "bambi/bambi.h"

#define BF_XV_MAGIC 0x56584642u   /**< "BFXV" */
#define BF_XV_OUT_MAGIC 0x4f584642u /**< "BFXO" */
#define BF_XV_VERSION 3u

#define BF_XV_OPT_NO_INGEST 1u  /**< no scan this cycle: thrust/apply only (timeouts) */
#define BF_XV_OPT_NO_VEL 2u     /**< call thrust with vel_ned = NULL */

/** Status value recorded for a call that was not made. */
#define BF_XV_NOT_CALLED INT32_MAX
/** Bit pattern written into output buffers before each call ("left untouched" check). */
#define BF_XV_FILL_BITS 0x7fc0beefu

typedef struct {
    uint32_t magic;        /**< BF_XV_MAGIC (input) or BF_XV_OUT_MAGIC (output) */
    uint32_t version;      /**< BF_XV_VERSION */
    uint32_t n_sequences;
    uint32_t n_cycles;     /**< total over all sequences */
    uint32_t seq_size;     /**< sizeof(bf_xv_seq_t), checked by the runner */
    uint32_t cycle_size;   /**< sizeof(bf_xv_cycle_t) */
    uint32_t out_size;     /**< sizeof(bf_xv_out_t) */
    uint32_t seed;         /**< generator seed (informational) */
} bf_xv_header_t;

typedef struct {
    bf_avoidance_config_t cfg;
    uint32_t n_cycles;
    uint32_t seq_id;
} bf_xv_seq_t;

typedef struct {
    bf_obstacle_msg_t msg;
    uint64_t now_us;           /**< receive time of the scan, us */
    int64_t thrust_dt_us;      /**< thrust and apply run at now_us + this, us (may be < 0) */
    float yaw_rad;             /**< rad, NED */
    float vel_ned[3];          /**< m/s, NED */
    float thrust_sp_ned[3];    /**< normalised, NED */
    uint32_t opts;             /**< BF_XV_OPT_* */
} bf_xv_cycle_t;

/** Every output of one cycle; the report is copied field by field (no padding bytes). */
typedef struct {
    uint64_t time_us;
    int32_t init_status;
    int32_t ingest_status;
    int32_t thrust_status;
    int32_t apply_status;
    float thrust_ne[2];
    float thrust_sp_out_ned[3];
    float desired_thrust_ned[3];
    float lowest_distance_m;
    float lowest_distance_filtered_m;
    float avoidance_thrust_ne[2];
    float brake_thrust_ne[2];
    float brake_margin_m;
    float thrust_sp_ne[2];
    float obstacle_bearing_rad;
    int32_t last_status;
    uint32_t valid_count;
    uint32_t flags;
    uint32_t reserved;         /**< 0; keeps the record free of implicit padding */
} bf_xv_out_t;

/** Kinds of cycle in the timing statistics. */
enum {
    BF_XV_KIND_NO_INGEST = 0, /**< thrust + apply only */
    BF_XV_KIND_INGEST = 1,    /**< ingest (accepted or rejected) reusing the direction table */
    BF_XV_KIND_REBUILD = 2,   /**< ingest that rebuilt the direction table (new increment/offset) */
    BF_XV_N_KINDS = 3
};

/** Profiles in the statistics: indexed by bf_profile_t (spec, thesis2018, eq2018). */
#define BF_XV_N_PROFILES 3
/** Second index: did the braking layer act in that cycle (BF_AVOIDANCE_FLAG_BRAKING)? */
#define BF_XV_N_BRAKE 2
/** Calls timed separately, in cycle order. */
enum { BF_XV_CALL_INGEST = 0, BF_XV_CALL_THRUST = 1, BF_XV_CALL_APPLY = 2, BF_XV_N_CALLS = 3 };

/**
 * Timing of the run, in ticks of the MPS2 FPGAIO COUNTER (all zero on the host).
 * A tick is calib_loop_insns / calib_loop_ticks instructions under qemu -icount.
 * Each call has its own bracket, so each carries one bracket overhead (empty_ticks /
 * empty_n). Indices: [profile][kind][braked][call].
 */
typedef struct {
    uint32_t magic;              /**< BF_XV_OUT_MAGIC */
    uint32_t n_measured;         /**< cycles timed (sequences with a failed init excluded) */
    uint64_t ticks[BF_XV_N_PROFILES][BF_XV_N_KINDS][BF_XV_N_BRAKE][BF_XV_N_CALLS]; /**< tick sums */
    uint32_t n[BF_XV_N_PROFILES][BF_XV_N_KINDS][BF_XV_N_BRAKE];         /**< cycles in each sum */
    uint32_t max_ticks[BF_XV_N_PROFILES][BF_XV_N_KINDS][BF_XV_N_BRAKE]; /**< largest cycle (3 calls) */
    uint32_t calib_loop_insns;   /**< instructions of the calibration loop */
    uint32_t calib_loop_ticks;   /**< its ticks */
    uint64_t empty_ticks;        /**< tick sum of empty_n empty brackets (timing overhead) */
    uint32_t empty_n;
    uint32_t reserved;
} bf_xv_stats_t;

_Static_assert(sizeof(bf_xv_header_t) == 32, "bf_xv_header_t layout");
_Static_assert(sizeof(bf_xv_seq_t) == 88, "bf_xv_seq_t layout");
_Static_assert(sizeof(bf_xv_cycle_t) == 216, "bf_xv_cycle_t layout");
_Static_assert(sizeof(bf_xv_out_t) == 112, "bf_xv_out_t layout");
_Static_assert(sizeof(bf_xv_stats_t) == 608, "bf_xv_stats_t layout");

/** Platform clock, ticks of a free-running counter (0 on the host). */
uint32_t bf_xv_clock_ticks(void);

/** Run a loop of exactly n_iter * 2 instructions (plus a constant); 0 on the host. */
void bf_xv_clock_calib_loop(uint32_t n_iter);

#endif /* BAMBI_BF_XV_H */
