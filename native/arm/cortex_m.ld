/* SPDX-License-Identifier: BSD-3-Clause */
/* Bare-metal test image for the QEMU MPS2 boards (mps2-an386 Cortex-M4,
 * mps2-an500 Cortex-M7). Code and .data's load image live in ZBT SSRAM1 at 0
 * (where the vector table must be); RAM is ZBT SSRAM2/3 at 0x20000000, which
 * both images map (the PSRAM at 0x21000000 exists on the AN386 only). */
ENTRY(bf_xv_reset_handler)

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

_stack_size = 64K;

SECTIONS
{
    .text :
    {
        KEEP(*(.isr_vector))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > CODE

    .data : ALIGN(8)
    {
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(8);
        _edata = .;
    } > RAM AT > CODE
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(8)
    {
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        _ebss = .;
    } > RAM

    /* newlib's _sbrk grows the heap from `end` towards the stack. */
    . = ALIGN(8);
    end = .;
    _end = .;

    _estack = ORIGIN(RAM) + LENGTH(RAM);
    _sstack = _estack - _stack_size;
    ASSERT(end <= _sstack, "RAM overflow: .data + .bss collide with the stack")
}
