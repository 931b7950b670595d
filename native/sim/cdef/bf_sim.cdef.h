/* CFFI-visible subset of bambi_sim/bf_sim.h; values come from the C header. */
typedef enum {
    BF_SIM_OK = 0,
    BF_SIM_ERR_NULL = ...,
    BF_SIM_ERR_VEHICLE = ...,
    BF_SIM_ERR_FCU = ...,
    BF_SIM_ERR_LIDAR = ...,
    BF_SIM_ERR_ENV = ...,
    BF_SIM_ERR_RATES = ...,
    BF_SIM_ERR_WORLD = ...,
    BF_SIM_ERR_STATE = ...,
    BF_SIM_ERR_SETPOINT = ...,
    BF_SIM_ERR_TRACK = ...,
    BF_SIM_ERR_AVOIDANCE = ...,
    BF_SIM_ERR_LIDAR_DROPOUT = ...,
    BF_SIM_ERR_LIDAR_LATENCY = ...
} bf_sim_status_t;
typedef enum {
    BF_SIM_EXIT_RUNNING = 0,
    BF_SIM_EXIT_COLLISION = ...,
    BF_SIM_EXIT_GROUND = ...,
    BF_SIM_EXIT_INVALID_SETPOINT = ...,
    BF_SIM_EXIT_NONFINITE = ...,
    BF_SIM_EXIT_LOG_FULL = ...
} bf_sim_exit_t;
typedef enum { BF_SIM_LIDAR_ORIGINAL = ..., BF_SIM_LIDAR_SPEC = ... } bf_sim_lidar_convention_t;
#define BF_SIM_LIDAR_RING ...
#define BF_SIM_LIDAR_LINK_QUEUE ...
#define BF_SIM_LOG_T_S ...
#define BF_SIM_LOG_POS_N ...
#define BF_SIM_LOG_POS_E ...
#define BF_SIM_LOG_POS_D ...
#define BF_SIM_LOG_VEL_N ...
#define BF_SIM_LOG_VEL_E ...
#define BF_SIM_LOG_VEL_D ...
#define BF_SIM_LOG_ACC_N ...
#define BF_SIM_LOG_ACC_E ...
#define BF_SIM_LOG_ACC_D ...
#define BF_SIM_LOG_POS_SP_N ...
#define BF_SIM_LOG_POS_SP_E ...
#define BF_SIM_LOG_POS_SP_D ...
#define BF_SIM_LOG_VEL_SP_N ...
#define BF_SIM_LOG_VEL_SP_E ...
#define BF_SIM_LOG_VEL_SP_D ...
#define BF_SIM_LOG_ACC_SP_N ...
#define BF_SIM_LOG_ACC_SP_E ...
#define BF_SIM_LOG_ACC_SP_D ...
#define BF_SIM_LOG_POS_EST_N ...
#define BF_SIM_LOG_POS_EST_E ...
#define BF_SIM_LOG_POS_EST_D ...
#define BF_SIM_LOG_THR_DES_N ...
#define BF_SIM_LOG_THR_DES_E ...
#define BF_SIM_LOG_THR_DES_D ...
#define BF_SIM_LOG_THR_SP_N ...
#define BF_SIM_LOG_THR_SP_E ...
#define BF_SIM_LOG_THR_SP_D ...
#define BF_SIM_LOG_AVOID_N ...
#define BF_SIM_LOG_AVOID_E ...
#define BF_SIM_LOG_ROLL ...
#define BF_SIM_LOG_PITCH ...
#define BF_SIM_LOG_YAW ...
#define BF_SIM_LOG_YAW_SP ...
#define BF_SIM_LOG_TILT ...
#define BF_SIM_LOG_TILT_SP ...
#define BF_SIM_LOG_OMEGA ...
#define BF_SIM_LOG_THRUST_CMD ...
#define BF_SIM_LOG_LIDAR_MIN ...
#define BF_SIM_LOG_LIDAR_MIN_FILT ...
#define BF_SIM_LOG_CLEARANCE ...
#define BF_SIM_LOG_WIND_N ...
#define BF_SIM_LOG_WIND_E ...
#define BF_SIM_LOG_WIND_D ...
#define BF_SIM_LOG_CHANNELS ...

typedef struct {
    float mass_kg;
    int32_t n_rotors;
    float motor_constant_n_s2;
    float omega_max_rad_s;
    float omega_idle_rad_s;
    float motor_tau_up_s;
    float motor_tau_down_s;
    float rotor_drag_n_s_m_per_rad_s;
    float tilt_tau_s;
    float tilt_rate_max_rad_s;
    float yaw_tau_s;
    float yaw_rate_max_rad_s;
    float radius_m;
} bf_sim_vehicle_t;
typedef struct {
    float xy_p;
    float z_p;
    float xy_vel_p;
    float xy_vel_i;
    float xy_vel_d;
    float z_vel_p, z_vel_i, z_vel_d;
    float xy_vel_max_m_s;
    float z_vel_max_up_m_s;
    float z_vel_max_dn_m_s;
    float tilt_max_rad;
    float thr_min;
    float thr_max;
    float thr_xy_marg;
    float hover_thrust;
    float veld_lp_hz;
    int32_t acc_decouple;
    uint32_t period_us;
} bf_sim_fcu_t;
typedef struct {
    int32_t enabled;
    int32_t n_rays;
    float range_min_m, range_max_m;
    float first_bearing_frd_rad;
    float step_frd_rad;
    uint32_t period_us;
    int32_t sequential;
    float noise_std_m;
    float mount_frd_m[3];
    int32_t convention;
    uint8_t sensor_type;
    uint8_t reserved[3];
    float dropout_prob;
    uint32_t latency_us;
} bf_sim_lidar_t;
typedef struct {
    float wind_ned_m_s[3];
    float gust_std_m_s;
    float gust_tau_s;
    float pos_noise_std_m;
    float pos_noise_tau_s;
    float vel_noise_std_m_s;
    float vel_noise_tau_s;
    uint32_t dt_us;
    uint64_t seed;
} bf_sim_env_t;
typedef struct { float center_ned_m[3]; float half_extent_m[3]; float yaw_rad; } bf_sim_box_t;
typedef struct { float base_ned_m[3]; float radius_m; float height_m; } bf_sim_cylinder_t;
typedef struct { float a_ned_m[3]; float b_ned_m[3]; float radius_m; } bf_sim_member_t;
typedef struct {
    const bf_sim_box_t *boxes;
    int32_t n_boxes;
    const bf_sim_cylinder_t *cylinders;
    int32_t n_cylinders;
    const bf_sim_member_t *members;
    int32_t n_members;
    int32_t ground;
} bf_sim_world_t;
typedef struct {
    float pos_ned_m[3];
    float vel_ned_m_s[3];
    float acc_ned_m_s2[3];
    float yaw_rad;
    float yaw_rate_rad_s;
} bf_sim_setpoint_t;
typedef struct {
    const float *pos_ned_m;
    const float *vel_ned_m_s;
    const float *acc_ned_m_s2;
    const float *yaw_rad;
    const float *yaw_rate_rad_s;
    int64_t n;
    uint64_t t0_us;
    uint32_t period_us;
} bf_sim_track_t;
typedef struct {
    uint64_t t_us;
    double pos_ned_m[3];
    double vel_ned_m_s[3];
    double body_z_ned[3];
    double yaw_rad;
    double omega_rad_s;
} bf_sim_state_t;
typedef struct {
    float pos_est_ned_m[3];
    float vel_est_ned_m_s[3];
    float vel_dot_ned_m_s2[3];
    float vel_sp_ned_m_s[3];
    float acc_sp_ned_m_s2[3];
    float vel_int_ned[3];
    float thr_des_ned[3];
    float thr_sp_ned[3];
    float avoid_ne[2];
    float thrust_cmd;
    float yaw_sp_rad;
    int32_t avoidance_status;
    uint32_t lidar_scans;
    uint32_t lidar_dropped;
    uint32_t lidar_lost;
    uint32_t lidar_delivered;
} bf_sim_fcu_state_t;
typedef struct bf_sim bf_sim_t;

uint64_t bf_sim_sizeof(void);
int32_t bf_sim_init(bf_sim_t *sim, const bf_sim_vehicle_t *vehicle, const bf_sim_fcu_t *fcu,
                    const bf_sim_lidar_t *lidar, const bf_sim_env_t *env,
                    const bf_sim_world_t *world, const bf_avoidance_config_t *avoidance,
                    const bf_sim_state_t *initial);
int32_t bf_sim_set_setpoint(bf_sim_t *sim, const bf_sim_setpoint_t *sp);
int32_t bf_sim_advance(bf_sim_t *sim, const bf_sim_track_t *track, uint64_t t_end_us,
                       uint32_t log_every, double *log_out, int64_t log_capacity,
                       int64_t *n_logged_out, int32_t *exit_out);
int32_t bf_sim_get_state(const bf_sim_t *sim, bf_sim_state_t *state_out);
int32_t bf_sim_get_fcu_state(const bf_sim_t *sim, bf_sim_fcu_state_t *fcu_out);
int32_t bf_sim_get_avoidance_report(const bf_sim_t *sim, bf_avoidance_report_t *report_out);
int32_t bf_sim_lidar_pop(bf_sim_t *sim, bf_obstacle_msg_t *msg_out);
void bf_sim_roll_pitch(const double body_z_ned[3], double yaw_rad, double *roll_out,
                       double *pitch_out);
int32_t bf_sim_world_raycast(const bf_sim_world_t *world, const double origin_ned[3],
                             const double dir_ned[3], double max_range_m, double *range_out);
double bf_sim_world_clearance(const bf_sim_world_t *world, const double p_ned[3]);
int32_t bf_sim_world_check(const bf_sim_world_t *world);
int32_t bf_sim_lidar_encode(const bf_sim_lidar_t *lidar, const double *range_m,
                            const int32_t *hit, uint64_t time_usec, bf_obstacle_msg_t *msg_out);
