"""PX4-in-the-loop parts that need no PX4: patch series bookkeeping, launcher input checks,
the lidar bridge's ray geometry and encoding (against hand-computed cases and scipy).

GIVEN the committed patch series and board label, and the bridge's scanner on the house world
WHEN they are read / a pose is ray-cast
THEN the series is well formed (every patch touches only its declared paths), bad launcher input
is refused naming the field, and the bridge's rays, ranges and encoding match independent math.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from bambi_fw.px4 import build as b
from bambi_fw.px4.launcher import Px4Sitl, Px4SitlError
from bambi_fw.px4.lidar_bridge import Scanner, lidar_preset, quat_to_r


def test_pinned_commit_and_submodules() -> None:
    p = b.read_pinned()
    assert re.fullmatch(r"[0-9a-f]{40}", p.commit)
    assert "src/modules/mavlink/mavlink" in p.submodules


def test_patch_series_touches_only_declared_paths() -> None:
    files = b.patch_files()
    assert [f.name.split(".")[0] for f in files] == [stem for stem, _, _ in b.SERIES]
    for f, (_, _, paths) in zip(files, b.SERIES):
        touched = set(re.findall(r"^diff --git a/(\S+) b/", f.read_text(), re.M))
        assert touched, f.name
        for t in touched:
            assert any(t == p or t.startswith(p + "/") for p in paths), (f.name, t)


def test_patch_hook_is_after_control_update_and_before_setpoints() -> None:
    text = (b.PATCH_DIR / "0003-mc_pos_control-bambi-avoidance-hook.patch").read_text()
    assert "+			_bambi_avoidance.update(now, _vehicle_control_mode.flag_armed" in text
    # the hook sits right above the block that builds the local position / attitude setpoints
    i = text.index("_bambi_avoidance.update(now")
    assert text.index("// Publish internal position control setpoints", i) > i


def test_braking_reaches_the_velocity_integrator_after_the_hook() -> None:
    # PX4's integrator already ran inside update(); the braking (not the repulsion) is fed back
    # to its tracking anti-windup right after the hook, with the thrust the controller produced
    text = (b.PATCH_DIR / "0003-mc_pos_control-bambi-avoidance-hook.patch").read_text()
    i = text.index("_bambi_avoidance.update(now")
    j = text.index("_control.trackThrustCorrectionXY(thr_sp_xy, brake_xy, dt);", i)
    assert text.index("const matrix::Vector2f thr_sp_xy(_control.thrustSetpoint());") < i < j
    assert "arw_gain = 2.f / _gain_vel_p(0)" in text
    assert "(rep.flags & BF_AVOIDANCE_FLAG_BRAKING) != 0u" in text and "rep.brake_thrust_ne[1]" in text


def test_board_label_disables_what_the_snapshot_lacks() -> None:
    lines = (b.NATIVE_PX4 / "bambi.px4board").read_text().split()
    assert "CONFIG_MODULES_GYRO_FFT=n" in lines and "CONFIG_MODULES_UXRCE_DDS_CLIENT=n" in lines


def test_library_compiles_native_src_in_place_with_ieee_flags() -> None:
    text = (b.PATCH_DIR / "0001-lib-bambi_avoidance.patch").read_text()
    assert "${BAMBI_FW_DIR}/native/src/*.c" in text  # the project's files, no copy
    for flag in ("-fno-reciprocal-math", "-fsigned-zeros", "-ftrapping-math", "-ffp-contract=off"):
        assert flag in text


def test_parameters_have_units_ranges_descriptions() -> None:
    yaml = pytest.importorskip("yaml")
    text = (b.PATCH_DIR / "0003-mc_pos_control-bambi-avoidance-hook.patch").read_text()
    body = text.split("+++ b/src/modules/mc_pos_control/module_bambi.yaml", 1)[1].split("\ndiff --git", 1)[0]
    doc = yaml.safe_load("\n".join(ln[1:] for ln in body.splitlines() if ln.startswith("+")))
    defs = doc["parameters"][0]["definitions"]
    for name in ("BF_EN", "BF_PROFILE", "BF_GAIN", "BF_FILT_CUT", "BF_FILT_RATE", "BF_TIMEOUT", "BF_FADE",
                 "BF_APPR_GAIN"):
        d = defs[name]
        assert d["description"]["short"] and "default" in d
        if d["type"] in ("float", "int32"):
            assert "min" in d and "max" in d
    assert defs["BF_TIMEOUT"]["unit"] == "ms" and defs["BF_FILT_CUT"]["unit"] == "Hz"
    # every PX4 parameter the hook maps to a config field is defined (BF_*) or PX4's own (MPC_*)
    hook = (b.PATCH_DIR / "0003-mc_pos_control-bambi-avoidance-hook.patch").read_text()
    for name in re.findall(r'\{"(BF_[A-Z_]+)",\s+offsetof', hook):
        assert name in defs


def test_launcher_rejects_bad_input_naming_the_field(tmp_path) -> None:
    with pytest.raises(Px4SitlError, match="speed"):
        Px4Sitl(workdir=tmp_path, speed=0.0)
    with pytest.raises(Px4SitlError, match="params"):
        Px4Sitl(workdir=tmp_path, params={"bf_en": 1})
    with pytest.raises(Px4SitlError, match=r"params\[BF_GAIN\]"):
        Px4Sitl(workdir=tmp_path, params={"BF_GAIN": math.nan})


def test_quaternion_rotation_matches_scipy() -> None:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    for _ in range(20):
        r = Rotation.from_euler("ZYX", rng.uniform(-math.pi, math.pi, 3) * [1, 0.4, 0.4])
        x, y, z, w = r.as_quat()
        assert np.allclose(quat_to_r(np.array([w, x, y, z])), r.as_matrix(), atol=1e-12)


def test_spec_rplidar_is_sent_clockwise_with_the_same_rays() -> None:
    orig = lidar_preset("rplidar", "original")
    spec = lidar_preset("rplidar", "spec")
    assert spec.step_frd_rad > 0 and orig.step_frd_rad < 0
    bear = lambda lp: sorted(round(math.remainder(lp.first_bearing_frd_rad + i * lp.step_frd_rad, 2 * math.pi), 9)  # noqa: E731
                             for i in range(lp.n_rays))
    assert bear(spec) == bear(orig)


def test_scanner_sees_a_wall_at_the_hand_computed_distance() -> None:
    from bambi_fw.sim import Box, World

    # a wall 10 m north of the origin (face at north = 9.5 m), 2 m tall; vehicle level at 1 m AGL
    w = World(boxes=(Box((10.0, 0.0, -1.0), (0.5, 20.0, 1.0), 0.0, "wall"),), ground=True, name="t")
    sc = Scanner(w, lidar_preset("rplidar", "spec"))
    m = sc.scan(np.array([0.0, 0.0, -1.0]), np.eye(3), 123)
    d = np.frombuffer(bytes(sc.ffi.buffer(m.distances_cm)), dtype=np.uint16)[:40]
    lp = sc.lidar
    k_fwd = int(np.argmin([abs(math.remainder(lp.first_bearing_frd_rad + i * lp.step_frd_rad, 2 * math.pi))
                           for i in range(40)]))
    b_fwd = lp.first_bearing_frd_rad + k_fwd * lp.step_frd_rad
    # 9.5 m is beyond the 6 m range: "no obstacle" is max_distance + 1 (MAVLink spec)
    assert int(m.max_distance_cm) == 600 and d[k_fwd] == 601
    # 5 m closer, a level ray hits the face at 4.5 m / cos(bearing) (sensor 0.1 m above the centre)
    m = sc.scan(np.array([5.0, 0.0, -1.0]), np.eye(3), 124)
    d = np.frombuffer(bytes(sc.ffi.buffer(m.distances_cm)), dtype=np.uint16)[:40]
    assert d[k_fwd] == round(4.5 / math.cos(b_fwd) * 100)
    assert m.frame == 12 and m.increment_f_deg > 0 and m.time_usec == 124
    assert sc.clearance(np.array([5.0, 0.0, -1.0])) == pytest.approx(4.5)


def test_sources_message_says_how_to_get_them() -> None:
    for words in ("px4-sitl-src.tar.gz", "PX4_GIT", "PX4_SRC_DIR", "make px4-sitl"):
        assert words in b.HOW_TO_GET


def test_without_sources_start_says_how_to_get_them(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("PX4_SRC_DIR", str(tmp_path / "no-tree"))
    monkeypatch.setenv("PX4_SITL_TARBALL", str(tmp_path / "no.tar.gz"))
    monkeypatch.delenv("PX4_GIT", raising=False)
    assert not b.sources_available() and b.built_binary() is None
    with pytest.raises(b.Px4SourcesUnavailable, match="px4-sitl-src.tar.gz"):
        b.prepare_sources(b.default_config())
    with pytest.raises(Px4SitlError, match="PX4_GIT"):
        Px4Sitl(workdir=tmp_path / "w").start()
