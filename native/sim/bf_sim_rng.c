/* SPDX-License-Identifier: BSD-3-Clause */
/* Own generator rather than rand(): the sequence must be identical on every libc. */
#include <math.h>
#include "bf_sim_internal.h"

#define PCG_MULT 6364136223846793005ULL
#define PCG_INC 1442695040888963407ULL

static uint32_t pcg_next(uint64_t *state)
{
    uint64_t old = *state;
    *state = old * PCG_MULT + PCG_INC;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

void bf_sim_rng_seed(uint64_t *state, uint64_t seed)
{
    *state = 0u;
    (void)pcg_next(state);
    *state += seed;
    (void)pcg_next(state);
}

double bf_sim_rng_uniform(uint64_t *state)
{
    /* (0, 1]: never 0, so log() in Box-Muller stays finite */
    return ((double)pcg_next(state) + 1.0) / 4294967296.0;
}

double bf_sim_rng_gauss(uint64_t *state)
{
    double u1 = bf_sim_rng_uniform(state);
    double u2 = bf_sim_rng_uniform(state);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}
