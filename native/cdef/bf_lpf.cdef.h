typedef struct { ...; } bf_lpf_t;
bf_status_t bf_lpf_init(bf_lpf_t *lpf, float sample_rate_hz, float cutoff_hz);
float bf_lpf_apply(bf_lpf_t *lpf, float sample);
