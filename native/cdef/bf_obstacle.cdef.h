#define BF_OBSTACLE_MAX_ELEMENTS ...
#define BF_OBSTACLE_UNUSED ...
#define BF_MAV_FRAME_GLOBAL ...
#define BF_MAV_FRAME_LOCAL_NED ...
#define BF_MAV_FRAME_BODY_FRD ...
typedef struct {
    uint64_t time_usec;
    uint16_t distances_cm[72];
    uint16_t min_distance_cm;
    uint16_t max_distance_cm;
    float increment_f_deg;
    float angle_offset_deg;
    uint8_t sensor_type;
    uint8_t increment_deg;
    uint8_t frame;
    uint8_t reserved;
} bf_obstacle_msg_t;
bf_status_t bf_obstacle_check(const bf_obstacle_msg_t *msg, int32_t profile);
