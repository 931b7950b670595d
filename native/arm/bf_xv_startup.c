/* SPDX-License-Identifier: BSD-3-Clause */
/*
 * Startup of the bare-metal cross-check image: vector table, reset handler
 * (FPU on, .data copied, .bss cleared, semihosting handles opened), the
 * FPGAIO cycle counter as the run clock, and a fault handler that exits
 * through semihosting so a crash never hangs the emulator.
 */
#include <stdint.h>
#include <stdlib.h>
#include "bf_xv.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void initialise_monitor_handles(void);
extern int main(int argc, char **argv);

void bf_xv_reset_handler(void);
void bf_xv_fault_handler(void);

/* System Control Block: coprocessor access control. */
#define BF_SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
/* MPS2 FPGAIO COUNTER: counts SYSCLK (25 MHz) from QEMU's virtual clock. */
#define BF_FPGAIO_COUNTER (*(volatile uint32_t *)0x40028018u)

/* Exit status of the image when it faults: 100 + the exception number. */
#define BF_XV_EXIT_FAULT 100

typedef void (*bf_xv_vector_t)(void);

__attribute__((section(".isr_vector"), used))
const bf_xv_vector_t bf_xv_vectors[16] = {
    (bf_xv_vector_t)(uintptr_t)&_estack,
    bf_xv_reset_handler,
    bf_xv_fault_handler, /* NMI */
    bf_xv_fault_handler, /* HardFault */
    bf_xv_fault_handler, /* MemManage */
    bf_xv_fault_handler, /* BusFault */
    bf_xv_fault_handler, /* UsageFault */
    0, 0, 0, 0,
    bf_xv_fault_handler, /* SVCall */
    bf_xv_fault_handler, /* DebugMonitor */
    0,
    bf_xv_fault_handler, /* PendSV */
    bf_xv_fault_handler, /* SysTick */
};

void bf_xv_fault_handler(void)
{
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    exit(BF_XV_EXIT_FAULT + (int)(ipsr & 0x1ffu));
}

void bf_xv_reset_handler(void)
{
    /* CP10 and CP11 full access; the barriers make the FPU usable before the
     * first floating-point instruction (the compiler may emit one in memcpy). */
    BF_SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");
    uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    initialise_monitor_handles();
    exit(main(0, 0));
}

uint32_t bf_xv_clock_ticks(void)
{
    return BF_FPGAIO_COUNTER;
}

void bf_xv_clock_calib_loop(uint32_t n_iter)
{
    /* Exactly two instructions per iteration: subs + bne. */
    __asm volatile("1:\n\t"
                   "subs %0, %0, #1\n\t"
                   "bne 1b"
                   : "+r"(n_iter)
                   :
                   : "cc");
}
