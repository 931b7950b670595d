/* SPDX-License-Identifier: BSD-3-Clause */
/* Host side of the runner's platform hooks: no cycle counter, no timing. */
#include "bf_xv.h"

uint32_t bf_xv_clock_ticks(void)
{
    return 0u;
}

void bf_xv_clock_calib_loop(uint32_t n_iter)
{
    (void)n_iter;
}
