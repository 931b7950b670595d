#define BF_FRAME_MSGID_OBSTACLE_DISTANCE ...
#define BF_FRAME_MSGID_CA_STATUS ...
#define BF_FRAME_MAX_LEN ...
#define BF_FRAME_STEP_INGEST ...
#define BF_FRAME_STEP_THRUST ...
#define BF_FRAME_STEP_APPLY ...
#define BF_FRAME_STEP_VELOCITY ...
typedef enum {
    BF_FRAME_OK = ...,
    BF_FRAME_BAD_CRC = ...,
    BF_FRAME_UNKNOWN_ID = ...,
    BF_FRAME_BAD_INCOMPAT = ...
} bf_frame_result_t;
typedef enum {
    BF_FRAME_KIND_OTHER = ...,
    BF_FRAME_KIND_OBSTACLE = ...,
    BF_FRAME_KIND_CA_STATUS = ...
} bf_frame_kind_t;
typedef struct {
    uint64_t time_usec;
    float desired_thrust_ned[3];
    float lowest_distance_m;
    float lowest_distance_filtered_m;
    float avoidance_thrust_ne[2];
    float thrust_sp_ne[2];
    float obstacle_bearing_rad;
    int16_t last_status;
    uint8_t flags;
    uint8_t reserved[5];
} bf_frame_ca_status_t;
typedef struct {
    uint64_t offset;
    uint64_t now_us;
    uint32_t msgid;
    int32_t result;
    int32_t kind;
    int32_t ingest_status;
    int32_t thrust_status;
    int32_t apply_status;
    uint32_t steps_run;
    uint16_t length;
    uint16_t checksum;
    uint8_t version;
    uint8_t payload_len;
    uint8_t incompat_flags;
    uint8_t compat_flags;
    uint8_t seq;
    uint8_t sysid;
    uint8_t compid;
    uint8_t is_signed;
    float thrust_ne[2];
    float thrust_sp_ned[3];
    uint32_t reserved;
    bf_obstacle_msg_t obstacle;
    bf_frame_ca_status_t ca_status;
} bf_frame_record_t;
typedef struct {
    uint64_t t0_us;
    uint32_t byte_ns;
    uint32_t steps;
    float yaw_rad;
    float vel_ned[3];
    float thrust_sp_ned[3];
    uint32_t reserved;
} bf_frame_cycle_t;
typedef struct {
    uint64_t bytes;
    uint64_t garbage_bytes;
    uint32_t accepted;
    uint32_t bad_crc;
    uint32_t unknown_id;
    uint32_t bad_incompat;
    uint32_t obstacle;
    uint32_t ca_status;
    uint32_t ingest_ok;
    uint32_t ingest_rejected;
} bf_frame_stats_t;
typedef struct {
    size_t consumed;
    size_t records;
    uint32_t frames;
    uint32_t accepted;
    uint32_t obstacles;
    uint32_t ingested;
} bf_frame_feed_result_t;
typedef struct {
    uint32_t msgid;
    uint8_t known;
    uint8_t crc_extra;
    uint8_t min_len;
    uint8_t max_len;
} bf_frame_msg_info_t;
typedef struct { ...; } bf_frame_parser_t;
bf_status_t bf_frame_parser_init(bf_frame_parser_t *p);
bf_status_t bf_frame_cycle_default(bf_frame_cycle_t *cycle_out);
bf_status_t bf_frame_feed(bf_frame_parser_t *p, const uint8_t *data, size_t n,
                          bf_frame_record_t *frames_out, size_t cap,
                          bf_frame_feed_result_t *result_out);
bf_status_t bf_frame_feed_avoid(bf_frame_parser_t *p, bf_avoidance_t *av,
                                const bf_frame_cycle_t *cycle, const uint8_t *data, size_t n,
                                bf_frame_record_t *frames_out, size_t cap,
                                bf_frame_feed_result_t *result_out);
bf_status_t bf_frame_get_stats(const bf_frame_parser_t *p, bf_frame_stats_t *stats_out);
bf_status_t bf_frame_msg_lookup(uint32_t msgid, bf_frame_msg_info_t *info_out);
