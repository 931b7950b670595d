"""Camera presets against their data sheets, GSD and trigger distance by hand."""

from __future__ import annotations

import math

import pytest

from bambi_fw.coverage import PRESETS, Camera, CoverageInputError


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_preset_geometry_matches_the_data_sheet_field_of_view(name: str) -> None:
    p = PRESETS[name]
    if len(p.sheet_fov_deg) == 2:
        assert p.hfov_deg == pytest.approx(p.sheet_fov_deg[0], abs=1.0)
        assert p.vfov_deg == pytest.approx(p.sheet_fov_deg[1], abs=1.0)
    else:
        assert p.dfov_deg == pytest.approx(p.sheet_fov_deg[0], abs=1.0)


def test_gsd_and_trigger_distance_by_hand() -> None:
    cam = Camera.from_preset("flir-640-13", 40.0, overlap=0.2, front_overlap=0.5)
    # GSD = h * pitch / f = 40 m * 17 um / 13 mm = 5.23 cm
    assert cam.gsd_cm_px == pytest.approx(40.0 * 17e-6 / 13e-3 * 100.0, rel=1e-9)
    # along-track footprint 2 h tan(vfov/2) with vfov from the 512 px x 17 um sensor height
    length = 2 * 40.0 * (512 * 17e-3 / 2 / 13.0)
    assert cam.footprint_length_m == pytest.approx(length, rel=1e-9)
    assert cam.trigger_distance_m == pytest.approx(0.5 * length, rel=1e-9)
    assert math.isnan(Camera(40.0, image_w_px=0).gsd_cm_px)
    with pytest.raises(CoverageInputError, match="front_overlap"):
        Camera(40.0, front_overlap=1.0)
    with pytest.raises(CoverageInputError, match="unknown"):
        Camera.from_preset("nope", 40.0)
