/* SPDX-License-Identifier: BSD-3-Clause */
/*
 * Host harness for deterministic instruction counts: runs bf_avoidance_batch
 * over the first N cycles of a workload file written by
 * bambi_fw.bench.workload.Workload.write(), with the same arrays the Python
 * Avoidance.batch() passes (setpoints, thrust, distances and statuses out).
 *
 *   valgrind --tool=callgrind --toggle-collect=bf_avoidance_batch \
 *       ./bf_bench_batch workload.bin N
 *
 * Counting two values of N and taking the difference removes the one-off cost
 * of the first scan (element-direction table build). Hosted C, not firmware.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bambi/bambi.h"

typedef struct {
    size_t n;
    bf_obstacle_msg_t *msgs;
    float *yaw_rad;
    uint64_t *now_us;
    float *thrust_sp_ned;
} workload_t;

static int read_exact(FILE *fh, void *dst, size_t bytes)
{
    return fread(dst, 1, bytes, fh) == bytes ? 0 : -1;
}

static int workload_read(const char *path, workload_t *w)
{
    FILE *fh = fopen(path, "rb");
    if (fh == NULL) {
        return -1;
    }
    char magic[4];
    uint32_t hdr[3];
    int rc = read_exact(fh, magic, sizeof magic) || read_exact(fh, hdr, sizeof hdr);
    if (rc != 0 || memcmp(magic, "BFBW", 4) != 0 || hdr[0] != 1u ||
        hdr[2] != (uint32_t)sizeof(bf_obstacle_msg_t)) {
        fclose(fh);
        return -2;
    }
    w->n = hdr[1];
    w->msgs = malloc(w->n * sizeof *w->msgs);
    w->yaw_rad = malloc(w->n * sizeof *w->yaw_rad);
    w->now_us = malloc(w->n * sizeof *w->now_us);
    w->thrust_sp_ned = malloc(3u * w->n * sizeof *w->thrust_sp_ned);
    if (!w->msgs || !w->yaw_rad || !w->now_us || !w->thrust_sp_ned ||
        read_exact(fh, w->msgs, w->n * sizeof *w->msgs) ||
        read_exact(fh, w->yaw_rad, w->n * sizeof *w->yaw_rad) ||
        read_exact(fh, w->now_us, w->n * sizeof *w->now_us) ||
        read_exact(fh, w->thrust_sp_ned, 3u * w->n * sizeof *w->thrust_sp_ned)) {
        fclose(fh);
        return -3;
    }
    fclose(fh);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s WORKLOAD N\n", argv[0]);
        return 2;
    }
    workload_t w;
    const int rc = workload_read(argv[1], &w);
    if (rc != 0) {
        fprintf(stderr, "%s: cannot read workload (%d)\n", argv[1], rc);
        return 2;
    }
    const size_t n = (size_t)strtoul(argv[2], NULL, 10);
    if (n == 0u || n > w.n) {
        fprintf(stderr, "N must be in [1, %zu]\n", w.n);
        return 2;
    }
    float *thrust_ne = calloc(2u * n, sizeof(float));
    float *thrust_sp_out = calloc(3u * n, sizeof(float));
    float *distance = calloc(2u * n, sizeof(float));
    int32_t *status = calloc(3u * n, sizeof(int32_t));
    if (!thrust_ne || !thrust_sp_out || !distance || !status) {
        return 2;
    }
    bf_avoidance_config_t cfg;
    bf_avoidance_t av;
    if (bf_avoidance_config_default(&cfg) != BF_OK || bf_avoidance_init(&av, &cfg) != BF_OK) {
        return 2;
    }
    const bf_status_t st = bf_avoidance_batch(&av, n, w.msgs, w.yaw_rad, w.now_us, NULL,
                                              w.thrust_sp_ned, thrust_ne, thrust_sp_out,
                                              distance, status);
    size_t rejected = 0u;
    double checksum = 0.0;
    for (size_t k = 0; k < n; ++k) {
        rejected += status[3u * k] < 0;
        checksum += (double)thrust_sp_out[3u * k] + (double)thrust_sp_out[3u * k + 1u];
    }
    printf("n=%zu status=%d rejected=%zu checksum=%.9g\n", n, (int)st, rejected, checksum);
    return st == BF_OK && rejected == 0u ? 0 : 1;
}
