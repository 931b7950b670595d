"""Firmware report parts that need no PX4 build: flag order, CPU options, the cycle model, the budget.

GIVEN hand-written compile commands, instructions and instruction counts
WHEN they are read / classified / turned into a CPU share
THEN the override check follows the command line's last-wins rule, the cycle model gives the
Cortex-M timings by hand, and the share is insns x CPI x rate / clock.
"""

from __future__ import annotations

import pytest

from bambi_fw.px4 import fmu
from bambi_fw.px4.build import fmu_config, label_file


def test_override_must_come_after_px4s_flag() -> None:
    px4 = ("-Os", "-fno-signed-zeros", "-fno-trapping-math", "-freciprocal-math")
    good = ("arm-none-eabi-gcc", *px4, *fmu.OVERRIDES, "-c", "x.c")
    assert all(fmu.flag_order_ok(good).values())
    # an override before PX4's flag loses (gcc: the last of -fX / -fno-X wins)
    early = ("arm-none-eabi-gcc", "-fno-reciprocal-math", *px4, "-fsigned-zeros", "-ftrapping-math", "-c", "x.c")
    res = fmu.flag_order_ok(early)
    assert res == {"-freciprocal-math": False, "-fno-signed-zeros": True, "-fno-trapping-math": True}
    assert not any(fmu.flag_order_ok(("gcc", *px4)).values())


def test_cpu_options_are_taken_from_the_command() -> None:
    args = ("ccache", "arm-none-eabi-gcc", "-mcpu=cortex-m7", "-mthumb", "-mfpu=fpv5-d16", "-mfloat-abi=hard",
            "-Os", "-mno-unaligned-access-x", "-c", "a.c")
    assert fmu.cpu_flags(args) == ("-mcpu=cortex-m7", "-mthumb", "-mfpu=fpv5-d16", "-mfloat-abi=hard")
    assert fmu._compiler_args(args)[0] == "arm-none-eabi-gcc"


@pytest.mark.parametrize(("mn", "ops", "board", "cls", "cycles"), [
    ("vdiv.f32", "s0, s1, s2", "fmu-v4", "vdiv/vsqrt", 14),
    ("vsqrt.f32", "s0, s0", "fmu-v6x", "vdiv/vsqrt", 14),
    ("push", "{r4, r5, r6, lr}", "fmu-v4", "multiple", 5),
    ("vpush", "{d8, d9}", "fmu-v4", "multiple", 5),
    ("pop", "{r4, r5, r6, r7, pc}", "fmu-v4", "multiple", 9),
    ("ldmia.w", "r0, {r1-r4}", "fmu-v4", "multiple", 5),
    ("ldr.w", "r3, [r2, #8]", "fmu-v4", "load", 2),
    ("vldr", "s15, [r0]", "fmu-v4", "load", 2),
    ("str", "r3, [sp]", "fmu-v4", "store", 1),
    ("bne.n", "0x40", "fmu-v4", "branch", 3),
    ("bl", "0x1234", "fmu-v6x", "branch", 2),
    ("bic", "r0, r0, #1", "fmu-v4", "alu", 1),
    ("vmul.f32", "s0, s1, s2", "fmu-v4", "fpu", 1),
    ("udiv", "r0, r1, r2", "fmu-v4", "div", 12),
])
def test_cycle_model_by_hand(mn: str, ops: str, board: str, cls: str, cycles: int) -> None:
    assert fmu.cycle_model(mn, ops, board) == (cls, cycles)


def test_cpu_share_by_hand() -> None:
    # 10,000 instructions at CPI 1.5, 250 Hz, on 168 MHz: 3.75e6 / 168e6 = 2.232 %
    assert fmu.cpu_share(10_000, "fmu-v4", 1.5) == pytest.approx(3.75e6 / 168e6)
    assert fmu.cpu_share(10_000, "fmu-v6x", 1.0, rate_hz=100.0) == pytest.approx(1e6 / 480e6)


def test_fmu_boards_have_their_label_and_tree() -> None:
    text = label_file("fmu-v6x").read_text().split()
    for opt in ("CONFIG_DRIVERS_UAVCAN=n", "CONFIG_MODULES_GYRO_FFT=n", "CONFIG_MODULES_UXRCE_DDS_CLIENT=n"):
        assert opt in text
    assert fmu_config("fmu-v4").target == "px4_fmu-v4_bambi"
    assert fmu_config("fmu-v6x", patched=False).src_dir != fmu_config("fmu-v6x").src_dir
    with pytest.raises(ValueError, match="board"):
        fmu_config("fmu-v2")
