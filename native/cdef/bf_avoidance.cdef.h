#define BF_AVOIDANCE_FLAG_ACTIVE ...
#define BF_AVOIDANCE_FLAG_STALE ...
#define BF_AVOIDANCE_FLAG_SATURATED ...
#define BF_AVOIDANCE_FLAG_PROFILE_THESIS2018 ...
#define BF_AVOIDANCE_FLAG_NO_DATA ...
#define BF_AVOIDANCE_FLAG_BEARING_VALID ...
static const float BF_AVOIDANCE_THESIS2018_GAIN;
static const float BF_AVOIDANCE_MIN_DISTANCE_M;
typedef enum { BF_PROFILE_SPEC = 0, BF_PROFILE_THESIS2018 = 1 } bf_profile_t;
typedef struct {
    int32_t profile;
    float gain;
    float filter_sample_rate_hz;
    float filter_cutoff_hz;
    uint32_t timeout_us;
    uint32_t fade_us;
    float tilt_max_rad;
    float thr_max;
    float approach_gain;
    float hover_thrust;
} bf_avoidance_config_t;
typedef struct {
    uint64_t time_us;
    float desired_thrust_ned[3];
    float lowest_distance_m;
    float lowest_distance_filtered_m;
    float avoidance_thrust_ne[2];
    float thrust_sp_ne[2];
    float obstacle_bearing_rad;
    int32_t last_status;
    uint32_t valid_count;
    uint32_t flags;
} bf_avoidance_report_t;
typedef struct { ...; } bf_avoidance_t;
bf_status_t bf_avoidance_config_default(bf_avoidance_config_t *cfg_out);
bf_status_t bf_avoidance_config_check(const bf_avoidance_config_t *cfg);
bf_status_t bf_avoidance_init(bf_avoidance_t *av, const bf_avoidance_config_t *cfg);
bf_status_t bf_avoidance_ingest(bf_avoidance_t *av, const bf_obstacle_msg_t *msg, float yaw_rad,
                                uint64_t now_us);
bf_status_t bf_avoidance_thrust(bf_avoidance_t *av, uint64_t now_us, const float *vel_ned,
                                float thrust_ne_out[2]);
bf_status_t bf_avoidance_apply(bf_avoidance_t *av, const float thrust_sp_ned[3],
                               float thrust_sp_out_ned[3]);
bf_status_t bf_avoidance_get_report(const bf_avoidance_t *av, bf_avoidance_report_t *report_out);
bf_status_t bf_avoidance_batch(bf_avoidance_t *av, size_t n, const bf_obstacle_msg_t *msgs,
                               const float *yaw_rad, const uint64_t *now_us,
                               const float *vel_ned, const float *thrust_sp_ned,
                               float *thrust_ne_out, float *thrust_sp_out,
                               float *distance_out, int32_t *status_out);
