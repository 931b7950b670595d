bf_status_t bf_saturate_apply(const float thrust_sp_ned[3], const float avoid_ne[2],
                              float tan_tilt_max, float thr_max, float out_ned[3]);
