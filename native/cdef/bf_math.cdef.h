void bf_math_sincos_deg(float angle_deg, float *sin_out, float *cos_out);
void bf_math_sincos_rad(float angle_rad, float *sin_out, float *cos_out);
float bf_math_atan2(float y, float x);
