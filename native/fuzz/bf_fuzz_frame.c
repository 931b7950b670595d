/* SPDX-License-Identifier: BSD-3-Clause */
/**
 * libFuzzer target: raw bytes -> mavgen framing -> decode -> ingest -> thrust -> apply,
 * built with -fsanitize=fuzzer,address,undefined (bambi_fw/fuzz/runner.py, `make fuzz`).
 *
 * Input layout (bambi_fw/mavlink/corpus.py writes seeds in this layout):
 *   byte 0  mode bits  0: profile thesis2018 (else spec)
 *                      1: distance filter on (5 Hz cutoff at 20 Hz)
 *                      2: approach term on (gain 1) and the velocity passed to thrust
 *                      3: CRC repair: re-checksum every frame-shaped run first, so that
 *                         mutated payloads get past the CRC and into decode/ingest
 *                    4-5: link time per byte: 0, 86806 ns (115200 baud), 1 ms, 50 ms
 *                    6-7: yaw: 0, 0.7, -3.1 rad, NaN (every ingest must then be rejected)
 *   byte 1  seed of the chunk sizes path A feeds (1..64 bytes per feed call)
 *   byte 2  thrust setpoint, index into SETPOINTS (some invalid: apply must reject them)
 *   byte 3  vehicle velocity, index into VELOCITIES (some invalid: thrust must reject them)
 *   rest    the byte stream
 *
 * Two paths run over the same stream and must end in identical states:
 *   A  chunked feeds with room for one record per call (so every frame is seen
 *      on its own), ingest only inside the frame path, thrust/apply called here;
 *      every invariant is checked after every frame;
 *   B  one bf_frame_feed_avoid() call over the whole stream with all steps and
 *      no records (the benchmark entry point).
 * Invariants (a violation aborts, which libFuzzer reports as a crash):
 *   - framing: records are disjoint and in order, lengths follow from the header,
 *     a magic byte outside a frame always starts one, accounting adds up;
 *   - acceptance: OK iff the CRC recomputed here (own X.25) matches, UNKNOWN iff
 *     the id has no CRC_EXTRA, BAD_INCOMPAT iff a flag other than SIGNED;
 *   - decode: every field of #330 / #52330 equals the little-endian wire bytes,
 *     zero-extended;
 *   - module: a rejected frame, ingest, thrust or apply changes no state and no
 *     output; accepted outputs and the report are finite; the saturated setpoint
 *     respects the tilt / THR_MAX bound; an ingest earlier than the last one is
 *     rejected;
 *   - path A == path B (module state, report, parser totals).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bambi/bambi.h"

#define CFG_BYTES 4u

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "bf_fuzz_frame: invariant failed at %s:%d: %s\n", __FILE__, \
                    __LINE__, #cond);                                                 \
            abort();                                                                  \
        }                                                                             \
    } while (0)

static const float SETPOINTS[][3] = {
    {0.0f, 0.0f, -0.5f},  {0.1f, -0.2f, -0.6f}, {0.0f, 0.0f, 0.0f},   {0.9f, 0.9f, -0.9f},
    {0.0f, 0.0f, -1.0f},  {-0.3f, 0.4f, -0.1f}, {1000.0f, -1000.0f, -1000.0f},
    {0.0f, 0.0f, 1001.0f}, {NAN, 0.0f, -0.5f},  {0.0f, INFINITY, -0.5f}, {-0.0f, -0.0f, -0.0f},
    {1e-30f, -1e-30f, -1e-30f},
};
static const float VELOCITIES[][3] = {
    {0.0f, 0.0f, 0.0f}, {5.0f, 0.0f, 0.0f},   {-3.0f, 4.0f, 0.5f}, {1000.0f, 1000.0f, 0.0f},
    {1001.0f, 0.0f, 0.0f}, {NAN, 0.0f, 0.0f}, {0.0f, -INFINITY, 0.0f}, {0.2f, -0.1f, 0.0f},
};
#define N_SP (sizeof(SETPOINTS) / sizeof(SETPOINTS[0]))
#define N_VEL (sizeof(VELOCITIES) / sizeof(VELOCITIES[0]))

typedef struct {
    bf_avoidance_config_t cfg;
    bf_frame_cycle_t cycle;
    uint8_t chunk_seed;
    int use_vel;
} fuzz_cfg_t;

/* ---- independent wire helpers (not mavgen's) ---------------------------- */

static uint16_t x25_crc(const uint8_t *p, size_t n, uint8_t extra)
{
    uint16_t crc = 0xFFFFu;
    for (size_t i = 0; i <= n; ++i) {
        uint8_t b = i < n ? p[i] : extra;
        uint8_t t = (uint8_t)(b ^ (uint8_t)(crc & 0xFFu));
        t = (uint8_t)(t ^ (uint8_t)(t << 4));
        crc = (uint16_t)((crc >> 8) ^ ((uint16_t)t << 8) ^ ((uint16_t)t << 3) ^ (t >> 4));
    }
    return crc;
}

static uint16_t le16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static uint64_t le64(const uint8_t *p) { return (uint64_t)le32(p) | ((uint64_t)le32(p + 4) << 32); }
static int same_f32(float f, const uint8_t *p)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return u == le32(p);
}

static size_t header_len(uint8_t magic) { return magic == 0xFDu ? 10u : 6u; }

/* Frame-shaped runs get a correct CRC (mode bit 3). */
static void repair_crcs(uint8_t *s, size_t n)
{
    size_t i = 0;
    while (i < n) {
        const uint8_t magic = s[i];
        if ((magic != 0xFDu && magic != 0xFEu) || i + 3u > n) {
            ++i;
            continue;
        }
        const size_t hl = header_len(magic);
        const size_t len = s[i + 1];
        const int sig = magic == 0xFDu && (s[i + 2] & 1u);
        const size_t total = hl + len + 2u + (sig ? 13u : 0u);
        if (i + total > n) {
            ++i;
            continue;
        }
        const uint32_t msgid = magic == 0xFDu ? (uint32_t)s[i + 7] | ((uint32_t)s[i + 8] << 8) |
                                                    ((uint32_t)s[i + 9] << 16)
                                              : s[i + 5];
        bf_frame_msg_info_t info;
        (void)bf_frame_msg_lookup(msgid, &info);
        if (info.known) {
            const uint16_t crc = x25_crc(&s[i + 1], hl - 1u + len, info.crc_extra);
            s[i + hl + len] = (uint8_t)(crc & 0xFFu);
            s[i + hl + len + 1u] = (uint8_t)(crc >> 8);
        }
        i += total;
    }
}

static void decode_config(const uint8_t *d, fuzz_cfg_t *fc)
{
    CHECK(bf_avoidance_config_default(&fc->cfg) == BF_OK);
    CHECK(bf_frame_cycle_default(&fc->cycle) == BF_OK);
    const uint8_t mode = d[0];
    fc->cfg.profile = (mode & 1u) ? BF_PROFILE_THESIS2018 : BF_PROFILE_SPEC;
    fc->cfg.filter_cutoff_hz = (mode & 2u) ? 5.0f : 0.0f;
    fc->use_vel = (mode & 4u) != 0u;
    fc->cfg.approach_gain = fc->use_vel ? 1.0f : 0.0f;
    static const uint32_t byte_ns[4] = {0u, 86806u, 1000000u, 50000000u};
    static const float yaw[4] = {0.0f, 0.7f, -3.1f, NAN};
    fc->cycle.t0_us = 1000000u;
    fc->cycle.byte_ns = byte_ns[(mode >> 4) & 3u];
    fc->cycle.yaw_rad = yaw[(mode >> 6) & 3u];
    fc->chunk_seed = d[1];
    memcpy(fc->cycle.thrust_sp_ned, SETPOINTS[d[2] % N_SP], sizeof(fc->cycle.thrust_sp_ned));
    memcpy(fc->cycle.vel_ned, VELOCITIES[d[3] % N_VEL], sizeof(fc->cycle.vel_ned));
    fc->cycle.steps = BF_FRAME_STEP_INGEST | BF_FRAME_STEP_THRUST | BF_FRAME_STEP_APPLY |
                      (fc->use_vel ? BF_FRAME_STEP_VELOCITY : 0u);
}

/* ---- invariants --------------------------------------------------------- */

static int finite3(const float *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static void check_report(const bf_avoidance_t *av)
{
    bf_avoidance_report_t r;
    CHECK(bf_avoidance_get_report(av, &r) == BF_OK);
    CHECK(finite3(r.desired_thrust_ned));
    CHECK(isfinite(r.lowest_distance_m) && isfinite(r.lowest_distance_filtered_m));
    CHECK(r.lowest_distance_m >= 0.0f);
    CHECK(isfinite(r.avoidance_thrust_ne[0]) && isfinite(r.avoidance_thrust_ne[1]));
    CHECK(isfinite(r.thrust_sp_ne[0]) && isfinite(r.thrust_sp_ne[1]));
    CHECK(isfinite(r.obstacle_bearing_rad));
    CHECK(r.obstacle_bearing_rad >= -3.1416f && r.obstacle_bearing_rad <= 3.1416f);
    CHECK(r.valid_count <= BF_OBSTACLE_MAX_ELEMENTS);
    CHECK(r.last_status == BF_OK || r.last_status == BF_INFO_NO_VALID);
}

static void check_header(const uint8_t *s, size_t n, const bf_frame_record_t *rec)
{
    CHECK(rec->offset < n && rec->length >= 3u && rec->offset + rec->length <= n);
    const uint8_t *f = &s[rec->offset];
    CHECK(f[0] == 0xFDu || f[0] == 0xFEu);
    CHECK(rec->version == (f[0] == 0xFDu ? 2u : 1u));
    CHECK(rec->payload_len == f[1]);
    if (rec->result == BF_FRAME_BAD_INCOMPAT) {
        CHECK(rec->version == 2u && rec->length == 3u && (f[2] & ~1u) != 0u);
        CHECK(rec->incompat_flags == f[2] && rec->kind == BF_FRAME_KIND_OTHER);
        return;
    }
    const size_t hl = header_len(f[0]);
    const int sig = rec->version == 2u && (f[2] & 1u);
    CHECK(rec->length == hl + f[1] + 2u + (sig ? 13u : 0u));
    CHECK(rec->is_signed == (sig ? 1u : 0u));
    const uint32_t msgid = rec->version == 2u ? (uint32_t)f[7] | ((uint32_t)f[8] << 8) |
                                                    ((uint32_t)f[9] << 16)
                                              : f[5];
    CHECK(rec->msgid == msgid);
    const size_t h = rec->version == 2u ? 4u : 2u; /* seq, sysid, compid follow at h */
    CHECK(rec->seq == f[h] && rec->sysid == f[h + 1u] && rec->compid == f[h + 2u]);
    if (rec->version == 2u) {
        CHECK((f[2] & ~1u) == 0u && rec->incompat_flags == f[2] && rec->compat_flags == f[3]);
    }
    CHECK(rec->checksum == le16(&f[hl + f[1]]));
    bf_frame_msg_info_t info;
    CHECK(bf_frame_msg_lookup(msgid, &info) == BF_OK);
    if (!info.known) {
        CHECK(rec->result == BF_FRAME_UNKNOWN_ID);
        return;
    }
    const uint16_t crc = x25_crc(&f[1], hl - 1u + f[1], info.crc_extra);
    CHECK(rec->result == (crc == rec->checksum ? BF_FRAME_OK : BF_FRAME_BAD_CRC));
}

static void check_obstacle_decode(const uint8_t *pl, const bf_obstacle_msg_t *o)
{
    CHECK(o->time_usec == le64(&pl[0]));
    for (int j = 0; j < BF_OBSTACLE_MAX_ELEMENTS; ++j) {
        CHECK(o->distances_cm[j] == le16(&pl[8 + 2 * j]));
    }
    CHECK(o->min_distance_cm == le16(&pl[152]) && o->max_distance_cm == le16(&pl[154]));
    CHECK(o->sensor_type == pl[156] && o->increment_deg == pl[157]);
    CHECK(same_f32(o->increment_f_deg, &pl[158]) && same_f32(o->angle_offset_deg, &pl[162]));
    CHECK(o->frame == pl[166]);
}

static void check_ca_decode(const uint8_t *pl, const bf_frame_ca_status_t *c)
{
    CHECK(c->time_usec == le64(&pl[0]));
    for (int j = 0; j < 3; ++j) {
        CHECK(same_f32(c->desired_thrust_ned[j], &pl[8 + 4 * j]));
    }
    CHECK(same_f32(c->lowest_distance_m, &pl[20]));
    CHECK(same_f32(c->lowest_distance_filtered_m, &pl[24]));
    CHECK(same_f32(c->avoidance_thrust_ne[0], &pl[28]));
    CHECK(same_f32(c->avoidance_thrust_ne[1], &pl[32]));
    CHECK(same_f32(c->thrust_sp_ne[0], &pl[36]) && same_f32(c->thrust_sp_ne[1], &pl[40]));
    CHECK(same_f32(c->obstacle_bearing_rad, &pl[44]));
    CHECK(c->last_status == (int16_t)le16(&pl[48]) && c->flags == pl[50]);
}

static void check_decode(const uint8_t *s, const bf_frame_record_t *rec)
{
    if (rec->result != BF_FRAME_OK) {
        CHECK(rec->kind == BF_FRAME_KIND_OTHER && rec->steps_run == 0u);
        return;
    }
    uint8_t pl[256];
    memset(pl, 0, sizeof(pl));
    memcpy(pl, &s[rec->offset + header_len(s[rec->offset])], rec->payload_len);
    if (rec->msgid == BF_FRAME_MSGID_OBSTACLE_DISTANCE) {
        CHECK(rec->kind == BF_FRAME_KIND_OBSTACLE);
        check_obstacle_decode(pl, &rec->obstacle);
    } else if (rec->msgid == BF_FRAME_MSGID_CA_STATUS) {
        CHECK(rec->kind == BF_FRAME_KIND_CA_STATUS);
        check_ca_decode(pl, &rec->ca_status);
    } else {
        CHECK(rec->kind == BF_FRAME_KIND_OTHER);
    }
}

/* Thrust then apply on path A, with the rejected-input and bound checks. */
static void run_thrust_apply(bf_avoidance_t *av, const fuzz_cfg_t *fc, uint64_t now_us)
{
    bf_avoidance_t before;
    memcpy(&before, av, sizeof(before));
    float f[2] = {1234.5f, -1234.5f};
    const bf_status_t st = bf_avoidance_thrust(av, now_us, fc->use_vel ? fc->cycle.vel_ned : 0, f);
    if (st < 0) {
        CHECK(st == BF_ERR_THRUST_VELOCITY);
        CHECK(memcmp(&before, av, sizeof(before)) == 0);
        CHECK(f[0] == 1234.5f && f[1] == -1234.5f);
    } else {
        CHECK(st == BF_OK || st == BF_INFO_STALE || st == BF_INFO_NO_DATA);
        CHECK(isfinite(f[0]) && isfinite(f[1]));
    }
    memcpy(&before, av, sizeof(before));
    const float *sp = fc->cycle.thrust_sp_ned;
    float out[3] = {77.0f, 77.0f, 77.0f};
    const bf_status_t sa = bf_avoidance_apply(av, sp, out);
    if (sa < 0) {
        CHECK(sa == BF_ERR_APPLY_NOT_FINITE);
        CHECK(memcmp(&before, av, sizeof(before)) == 0);
        CHECK(out[0] == 77.0f && out[1] == 77.0f && out[2] == 77.0f);
    } else {
        CHECK(sa == BF_OK || sa == BF_INFO_SATURATED);
        CHECK(finite3(out) && out[2] == sp[2]);
        const float tz = fabsf(sp[2]);
        const float thr = fc->cfg.thr_max;
        const float lim_thr = thr * thr > tz * tz ? sqrtf(thr * thr - tz * tz) : 0.0f;
        const float lim_tilt = tz * tanf(fc->cfg.tilt_max_rad);
        const float lim = lim_thr < lim_tilt ? lim_thr : lim_tilt;
        const float norm = sqrtf(out[0] * out[0] + out[1] * out[1]);
        CHECK(norm <= lim * 1.0001f + 1e-6f);
    }
    check_report(av);
}

/* One #330 record of path A: rejected ingests change nothing, accepted ones move on. */
static void check_ingest(bf_avoidance_t *av, const bf_avoidance_t *before, const fuzz_cfg_t *fc,
                         const bf_frame_record_t *rec)
{
    CHECK(rec->steps_run == BF_FRAME_STEP_INGEST);
    const bf_status_t st = rec->ingest_status;
    if (st < 0) {
        CHECK(st == BF_ERR_OBSTACLE_INCREMENT || st == BF_ERR_OBSTACLE_RANGE ||
              st == BF_ERR_OBSTACLE_FRAME || st == BF_ERR_OBSTACLE_ANGLE ||
              st == BF_ERR_INGEST_YAW || st == BF_ERR_INGEST_TIME);
        CHECK(memcmp(before, av, sizeof(*av)) == 0);
    } else {
        CHECK(st == BF_OK || st == BF_INFO_NO_VALID);
        CHECK(!isnan(fc->cycle.yaw_rad));
        check_report(av);
        if (rec->now_us > 0u) {
            /* A scan that claims to be older than the last one must bounce. */
            bf_avoidance_t snap;
            memcpy(&snap, av, sizeof(snap));
            CHECK(bf_avoidance_ingest(av, &rec->obstacle, fc->cycle.yaw_rad, rec->now_us - 1u) ==
                  BF_ERR_INGEST_TIME);
            CHECK(memcmp(&snap, av, sizeof(snap)) == 0);
        }
    }
    run_thrust_apply(av, fc, rec->now_us);
}

/* Bytes outside every frame must be garbage: a magic there would have started one. */
static void check_coverage(const uint8_t *s, size_t n, const bf_frame_record_t *recs, size_t nrec,
                           const bf_frame_parser_t *p)
{
    const size_t pending = p->status.parse_state == MAVLINK_PARSE_STATE_IDLE ||
                                   p->status.parse_state == MAVLINK_PARSE_STATE_UNINIT
                               ? n
                               : (size_t)p->frame_start;
    size_t pos = 0;
    uint64_t framed = 0;
    for (size_t k = 0; k <= nrec; ++k) {
        const size_t next = k < nrec ? (size_t)recs[k].offset : pending;
        CHECK(next >= pos);
        for (; pos < next; ++pos) {
            CHECK(s[pos] != 0xFDu && s[pos] != 0xFEu);
        }
        if (k < nrec) {
            pos += recs[k].length;
            framed += recs[k].length;
        }
    }
    CHECK(pos <= n);
    bf_frame_stats_t st;
    CHECK(bf_frame_get_stats(p, &st) == BF_OK);
    CHECK(st.bytes == n);
    CHECK(st.garbage_bytes + framed + (n - pending) == n);
    CHECK(n - pending < BF_FRAME_MAX_LEN);
    CHECK(st.accepted + st.bad_crc + st.unknown_id + st.bad_incompat == nrec);
}

/* ---- the two paths ------------------------------------------------------ */

static size_t next_chunk(uint32_t *lcg)
{
    *lcg = *lcg * 1103515245u + 12345u;
    return 1u + ((*lcg >> 16) % 64u);
}

static size_t run_path_a(const uint8_t *s, size_t n, const fuzz_cfg_t *fc, bf_frame_parser_t *p,
                         bf_avoidance_t *av, bf_frame_record_t *recs)
{
    bf_frame_cycle_t cy = fc->cycle;
    cy.steps = BF_FRAME_STEP_INGEST; /* thrust/apply run here, checked one by one */
    uint32_t lcg = fc->chunk_seed;
    size_t pos = 0, nrec = 0;
    while (pos < n) {
        size_t chunk = next_chunk(&lcg);
        if (chunk > n - pos) {
            chunk = n - pos;
        }
        size_t done = 0;
        while (done < chunk) {
            bf_avoidance_t before;
            memcpy(&before, av, sizeof(before));
            bf_frame_feed_result_t res;
            CHECK(bf_frame_feed_avoid(p, av, &cy, &s[pos + done], chunk - done, &recs[nrec], 1u,
                                      &res) == BF_OK);
            CHECK(res.consumed >= 1u && res.consumed <= chunk - done);
            CHECK(res.records <= 1u && res.frames == res.records);
            done += res.consumed;
            if (res.records == 0u) {
                CHECK(done == chunk && memcmp(&before, av, sizeof(before)) == 0);
                continue;
            }
            const bf_frame_record_t *rec = &recs[nrec];
            CHECK(rec->offset + rec->length == pos + done); /* it ended on the last byte consumed */
            CHECK(nrec == 0u || rec->offset >= recs[nrec - 1u].offset + recs[nrec - 1u].length);
            check_header(s, n, rec);
            check_decode(s, rec);
            if (rec->kind == BF_FRAME_KIND_OBSTACLE) {
                check_ingest(av, &before, fc, rec);
            } else {
                CHECK(memcmp(&before, av, sizeof(before)) == 0);
            }
            ++nrec;
        }
        pos += chunk;
    }
    return nrec;
}

static void run_path_b(const uint8_t *s, size_t n, const fuzz_cfg_t *fc, bf_frame_parser_t *p,
                       bf_avoidance_t *av)
{
    bf_frame_feed_result_t res;
    CHECK(bf_frame_feed_avoid(p, av, &fc->cycle, s, n, 0, 0u, &res) == BF_OK);
    CHECK(res.consumed == n && res.records == 0u);
}

static void compare_paths(const bf_frame_parser_t *pa, const bf_avoidance_t *ava,
                          const bf_frame_parser_t *pb, const bf_avoidance_t *avb)
{
    bf_frame_stats_t sa, sb;
    CHECK(bf_frame_get_stats(pa, &sa) == BF_OK && bf_frame_get_stats(pb, &sb) == BF_OK);
    CHECK(sa.bytes == sb.bytes && sa.garbage_bytes == sb.garbage_bytes);
    CHECK(sa.accepted == sb.accepted && sa.bad_crc == sb.bad_crc);
    CHECK(sa.unknown_id == sb.unknown_id && sa.bad_incompat == sb.bad_incompat);
    CHECK(sa.obstacle == sb.obstacle && sa.ca_status == sb.ca_status);
    CHECK(sa.ingest_ok == sb.ingest_ok);
    CHECK(pa->status.parse_state == pb->status.parse_state);
    CHECK(memcmp(ava, avb, sizeof(*ava)) == 0);
}

#ifdef BF_FUZZ_CANARY
/* Planted bug for `bambi-fw fuzz --self-test`: a heap overflow behind an accepted
 * #330 with increment 0xA5 (none of the seeds has it), to prove findings are reported. */
static void canary(const bf_frame_record_t *recs, size_t nrec)
{
    for (size_t k = 0; k < nrec; ++k) {
        if (recs[k].kind == BF_FRAME_KIND_OBSTACLE && recs[k].obstacle.increment_deg == 0xA5u) {
            volatile uint8_t *buf = malloc(4);
            buf[recs[k].obstacle.increment_deg % 8u] = 1u;
            free((void *)buf);
        }
    }
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < CFG_BYTES) {
        return 0;
    }
    fuzz_cfg_t fc;
    decode_config(data, &fc);
    const size_t n = size - CFG_BYTES;
    uint8_t *s = malloc(n + 1u); /* exact-size heap copies: ASan sees every overrun */
    CHECK(s != 0);
    memcpy(s, data + CFG_BYTES, n);
    if (data[0] & 8u) {
        repair_crcs(s, n);
    }
    bf_frame_record_t *recs = malloc(sizeof(bf_frame_record_t) * (n / 3u + 1u));
    bf_frame_parser_t *pa = malloc(sizeof(*pa)), *pb = malloc(sizeof(*pb));
    bf_avoidance_t *ava = malloc(sizeof(*ava)), *avb = malloc(sizeof(*avb));
    CHECK(recs && pa && pb && ava && avb);
    memset(ava, 0, sizeof(*ava));
    memset(avb, 0, sizeof(*avb));
    CHECK(bf_frame_parser_init(pa) == BF_OK && bf_frame_parser_init(pb) == BF_OK);
    CHECK(bf_avoidance_init(ava, &fc.cfg) == BF_OK && bf_avoidance_init(avb, &fc.cfg) == BF_OK);

    const size_t nrec = run_path_a(s, n, &fc, pa, ava, recs);
    check_coverage(s, n, recs, nrec, pa);
    run_path_b(s, n, &fc, pb, avb);
    compare_paths(pa, ava, pb, avb);
#ifdef BF_FUZZ_CANARY
    canary(recs, nrec);
#endif
    free(s);
    free(recs);
    free(pa);
    free(pb);
    free(ava);
    free(avb);
    return 0;
}
