"""The patch in flight-controller firmware: the module's objects of the PX4 NuttX build.

GIVEN px4_fmu-v6x_bambi built from the shared sources (`make test` builds it when
px4-nuttx-src.tar.gz is there and then requires these tests; `make px4-fmu` builds fmu-v4 and the
unpatched boards too; without the NuttX sources they skip saying how to get them)
WHEN compile_commands.json is read, the module's objects of the firmware build are linked into the
cross-check runner and run in qemu-system-arm on 12,000 vectors, and the objects are compiled again
with -fstack-usage
THEN every module object is a native/src file compiled with PX4's flags followed by the module's
float overrides, the firmware objects compute the host build's bits (0 mismatches), the linked
functions are those of the firmware ELF, the module has no .data/.bss, and -fstack-usage leaves
the code unchanged.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bambi_fw.px4.build import HOW_TO_GET_NUTTX, ROOT, built_binary, fmu_config, fmu_sources_available

N_VECTORS = 12_000
BOARDS = ("fmu-v6x", "fmu-v4")


def _cfg(board: str):
    cfg = fmu_config(board)
    if built_binary(cfg) is None:
        msg = (f"px4_{board}_bambi not built: run `make px4-fmu`" if fmu_sources_available(cfg)
               else HOW_TO_GET_NUTTX)
        # make test builds fmu-v6x only (CI time); fmu-v4 runs here after `make px4-fmu`
        if board == "fmu-v6x" and os.environ.get("BAMBI_PX4_FMU_REQUIRED") == "1":
            pytest.fail(msg)
        pytest.skip(msg)
    return cfg


@pytest.mark.parametrize("board", BOARDS)
def test_module_objects_are_native_src_with_float_overrides(board: str) -> None:
    from bambi_fw.px4.fmu import PX4_FLOAT_FLAGS, compile_entries, cpu_flags, flag_order_ok

    cfg = _cfg(board)
    mine = compile_entries(cfg)
    assert sorted(e.source for e in mine) == sorted(p.resolve() for p in (ROOT / "native/src").glob("*.c"))
    for e in mine:
        # PX4's value-changing options are on the line (NuttX: -Os), the overrides come after them
        assert all(f in e.args for f in PX4_FLOAT_FLAGS), e.source.name
        assert all(flag_order_ok(e.args).values()), (e.source.name, flag_order_ok(e.args))
        assert "-Os" in e.args and "-Werror" in e.args and "-Wfloat-equal" in e.args
        assert e.obj.is_file()
    cpu = cpu_flags(mine[0].args)
    want = "-mcpu=cortex-m7" if board == "fmu-v6x" else "-mcpu=cortex-m4"
    assert want in cpu and "-mfloat-abi=hard" in cpu


@pytest.mark.parametrize("board", BOARDS)
def test_firmware_objects_match_host_bit_for_bit(board: str, tmp_path: Path) -> None:
    from bambi_fw.px4.fmu import check_firmware_objects

    cfg = _cfg(board)
    chk = check_firmware_objects(cfg, N_VECTORS, seed=1818, work=tmp_path)
    assert chk.n_vectors >= N_VECTORS
    assert chk.mismatches == 0, (chk.first_mismatch, chk.mismatch_fields)
    # the runner holds the firmware's own functions (same sizes as in the linked firmware)
    assert chk.sizes_match_elf
    assert all(str(cfg.build_dir) in o for o in chk.objects)
    by = chk.insns["by_kind"]
    assert by["spec_ingest"] > by["spec_no_ingest"] > 0 and by["thesis2018_ingest"] > 0


@pytest.mark.parametrize("board", BOARDS)
def test_module_has_no_data_and_stack_options_keep_the_code(board: str, tmp_path: Path) -> None:
    from bambi_fw.px4.fmu import compile_entries, module_symbols, nuttx_config_current, stack_usage

    cfg = _cfg(board)
    if not nuttx_config_current(cfg):
        pytest.skip(f"the tree holds another board's NuttX configuration: build px4_{board}_bambi again")
    syms = module_symbols(cfg.elf, [e.obj for e in compile_entries(cfg)])
    assert any(s["name"] == "bf_avoidance_apply" for s in syms)
    assert not [s for s in syms if s["type"] in "DdBb"], "module state lives in the caller's struct"
    st = stack_usage(cfg, tmp_path)
    assert st.same_code
    for fn in ("bf_avoidance_ingest", "bf_avoidance_thrust", "bf_avoidance_apply"):
        assert st.worst_case[fn] >= st.frames[fn] > 0 and st.qualifiers[fn] == "static"
        assert fn not in st.unresolved
    assert st.hook_frame is not None and st.hook_worst_case > st.worst_case["bf_avoidance_apply"]
    # mc_pos_control's Run() and the hook's deepest chain share wq:nav_and_controllers' stack with
    # the work queue's own frames and interrupt entries: keep them within 60 % of it (the hook's
    # frame was 808 B with the message and the scan on the stack; they now live in the object)
    assert st.wq_stack and st.run_frame
    assert st.run_frame + st.hook_worst_case <= 0.6 * st.wq_stack, (st.run_frame, st.hook_worst_case, st.wq_stack)


def test_without_the_overrides_px4s_flags_change_the_bits(tmp_path: Path) -> None:
    # the same commands minus the module's float overrides: -freciprocal-math and friends then
    # change results, so the bit-exact check above can fail and the overrides are what it proves
    from bambi_fw.px4.fmu import check_firmware_objects, without_overrides

    cfg = _cfg("fmu-v6x")
    objs = without_overrides(cfg, tmp_path / "objs")
    chk = check_firmware_objects(cfg, 3_000, seed=1818, work=tmp_path / "run", objects=objs)
    assert chk.mismatches > 0.05 * chk.n_cycles
