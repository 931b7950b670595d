"""The feasible generator's smallest pieces, each against a hand-derived or integrated truth.

- ``_clothoid_xy``: the plane curve whose heading is k1*s^2/2 after arc length s, so
  x(s) = int_0^s cos(k1 t^2 / 2) dt and y(s) = int_0^s sin(k1 t^2 / 2) dt (integrated here
  with scipy.integrate.quad, not through Fresnel integrals). Blends reach it only through
  ``_unit_blend``'s cache, so it is checked directly.
- ``_yaw_along_tangent``: heading atan2(east, north) of the horizontal tangent (NED), and the
  yaw rate ds/dt * dpsi/ds with dpsi/ds = (t_n c_e - t_e c_n) / (t_n^2 + t_e^2) for tangent t
  and its derivative c along the path; a vertical tangent (climb, descent) has no heading and
  holds the last defined one (the first defined one before it), at zero yaw rate.
- ``_heading``: a leg's direction, or None for a vertical leg.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from bambi_fw.trajectory.feasible import _heading, _yaw_along_tangent
from bambi_fw.trajectory.geometry import _clothoid_xy


@pytest.mark.parametrize("k1", [0.05, 1.0, 4.0 * 0.3, 7.5])
def test_clothoid_points_are_the_integrals_of_its_heading(k1: float) -> None:
    s = np.array([0.0, 0.1, 0.5, 1.3, 2.0])
    x, y = _clothoid_xy(s, k1)
    for si, xi, yi in zip(s, x, y):
        xq = quad(lambda t: math.cos(k1 * t * t / 2.0), 0.0, si)[0]
        yq = quad(lambda t: math.sin(k1 * t * t / 2.0), 0.0, si)[0]
        assert (xi, yi) == (pytest.approx(xq, abs=1e-9), pytest.approx(yq, abs=1e-9))


def test_clothoid_turns_left_and_stays_on_the_unit_speed_arc() -> None:
    s = np.linspace(0.0, 1.0, 201)
    x, y = _clothoid_xy(s, 2.0)
    assert np.all(y >= 0.0) and np.all(np.diff(x) > 0.0)     # heading 0..1 rad: left of +x, forward
    step = np.hypot(np.diff(x), np.diff(y))
    assert step.sum() == pytest.approx(1.0, abs=1e-5)         # arc length parameter


def _tangents(deg: list[float | None]) -> np.ndarray:
    """Unit tangents (north, east, down) from headings; None = straight up."""
    return np.array([[0.0, 0.0, -1.0] if d is None else [math.cos(math.radians(d)), math.sin(math.radians(d)), 0.0]
                     for d in deg])


def test_yaw_is_the_horizontal_tangents_heading_in_ned() -> None:
    tan = _tangents([0.0, 90.0, 180.0, -90.0, 45.0])
    yaw, rate = _yaw_along_tangent(tan, np.zeros_like(tan), np.ones(5))
    assert np.degrees(yaw) == pytest.approx([0.0, 90.0, 180.0, -90.0, 45.0])
    assert np.all(rate == 0.0)                                # straight: no turn


def test_vertical_tangents_hold_the_last_heading_and_the_first_before_it() -> None:
    tan = _tangents([None, None, 30.0, 60.0, None, None, -120.0, None])
    yaw, rate = _yaw_along_tangent(tan, np.zeros_like(tan), np.ones(8))
    assert np.degrees(yaw) == pytest.approx([30.0, 30.0, 30.0, 60.0, 60.0, 60.0, -120.0, -120.0])
    assert np.all(rate == 0.0)


def test_a_tangent_barely_off_vertical_has_its_heading() -> None:
    # h2 = 2e-12 > 1e-12: defined; h2 = 0.5e-12 < 1e-12: not
    tan = np.array([[1e-6, 1e-6, -1.0], [0.0, 7.07e-7, -1.0], [-1.0, 0.0, 0.0]])
    yaw, _ = _yaw_along_tangent(tan, np.zeros_like(tan), np.ones(3))
    assert np.degrees(yaw) == pytest.approx([45.0, 45.0, 180.0])


def test_an_all_vertical_path_faces_north() -> None:
    tan = _tangents([None, None, None])
    yaw, rate = _yaw_along_tangent(tan, np.ones_like(tan), np.full(3, 2.0))
    assert np.all(yaw == 0.0) and np.all(rate == 0.0)


@pytest.mark.parametrize("radius_m, speed_m_s, left", [(5.0, 4.0, True), (12.0, 1.5, False)])
def test_yaw_rate_on_a_circle_is_speed_over_radius(radius_m: float, speed_m_s: float, left: bool) -> None:
    """A circle of radius R flown at speed v turns at v/R (positive clockwise seen from above
    in NED, i.e. to the right); tangent t = (cos psi, sin psi, 0), dt/ds = +-(-sin psi, cos psi, 0)/R."""
    psi = np.radians([0.0, 33.0, 150.0, -70.0])
    tan = np.stack([np.cos(psi), np.sin(psi), np.zeros(4)], axis=1)
    sign = -1.0 if left else 1.0
    curv = sign * np.stack([-np.sin(psi), np.cos(psi), np.zeros(4)], axis=1) / radius_m
    yaw, rate = _yaw_along_tangent(tan, curv, np.full(4, speed_m_s))
    assert yaw == pytest.approx(psi)
    assert rate == pytest.approx(np.full(4, sign * speed_m_s / radius_m))


def test_yaw_rate_scales_with_a_tangent_that_is_not_unit() -> None:
    # t = (2, 0, 0), c = (0, 3, 0): dpsi/ds = (2 * 3 - 0) / 4 = 1.5 rad per unit of the parameter
    yaw, rate = _yaw_along_tangent(np.array([[2.0, 0.0, 0.0]]), np.array([[0.0, 3.0, 0.0]]), np.array([0.5]))
    assert yaw[0] == 0.0 and rate[0] == pytest.approx(0.75)
    # and the east/north parts of c enter with their own signs: t = (0, 2), c = (3, 0) -> -1.5
    _, rate = _yaw_along_tangent(np.array([[0.0, 2.0, 0.0]]), np.array([[3.0, 0.0, 0.0]]), np.array([1.0]))
    assert rate[0] == pytest.approx(-1.5)


def test_a_vertical_tangent_has_no_yaw_rate_whatever_its_derivative() -> None:
    tan = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    curv = np.array([[0.0, 1.0, 0.0], [0.0, 5.0, 0.0]])
    _, rate = _yaw_along_tangent(tan, curv, np.ones(2))
    assert rate[0] == pytest.approx(1.0) and rate[1] == 0.0


@pytest.mark.parametrize("v, deg", [((1.0, 0.0, 0.0), 0.0), ((0.0, 2.0, 5.0), 90.0), ((-3.0, -3.0, 0.0), -135.0),
                                    ((1e-8, 0.0, -1.0), 0.0), ((1e-9, 0.0, 0.0), 0.0)])  # 1e-9: the bound itself
def test_heading_of_a_leg(v: tuple[float, float, float], deg: float) -> None:
    assert math.degrees(_heading(np.array(v))) == pytest.approx(deg)  # type: ignore[arg-type]


@pytest.mark.parametrize("v", [(0.0, 0.0, -10.0), (9e-10, 0.0, 3.0), (0.0, -9e-10, 0.0)])
def test_a_vertical_leg_has_no_heading(v: tuple[float, float, float]) -> None:
    assert _heading(np.array(v)) is None


def test_tangents_all_below_the_heading_bound_face_north() -> None:
    # horizontal parts of 1.4e-7 (h2 = 2e-14 < 1e-12): no heading anywhere, not a 45 deg one
    tan = np.tile([1e-7, 1e-7, -1.0], (3, 1))
    yaw, rate = _yaw_along_tangent(tan, np.ones_like(tan), np.ones(3))
    assert yaw.shape == (3,) and np.all(yaw == 0.0) and np.all(rate == 0.0)
