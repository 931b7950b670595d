"""Pieces.evaluate and build_pieces against calculus and hand-worked corners.

Along arc length s the geometry must be a unit-speed curve: the tangent is d(position)/ds, the
curvature vector d(tangent)/ds and its derivative d(curvature)/ds. These are checked by central
differences (independent of the Fresnel and clothoid formulas used inside), along with the
hand-derived facts of a blend: it leaves along the incoming leg, arrives along the outgoing
one, turns in the plane of the two legs towards the inside, peaks at curvature 2 theta / L in
its middle, and ends where build_pieces says.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bambi_fw.trajectory.geometry import KIND_BLEND, KIND_LINE, KIND_STOP, build_pieces

#: 20 m north, then 15 m horizontally at 60 deg to the right (towards east) climbing 2 m: one corner
PATH = np.array([[0.0, 0.0, -10.0], [20.0, 0.0, -10.0], [20.0 + 7.5, 12.99038105676658, -12.0]])


def _pieces(blend_m: float = 6.0, stop_deg: float = 100.0, path: np.ndarray = PATH):  # type: ignore[no-untyped-def]
    return build_pieces(path, math.radians(stop_deg), lambda th: blend_m)


def test_pieces_of_one_blended_corner_in_order() -> None:
    pc = _pieces()
    assert list(pc.kind) == [KIND_STOP, KIND_LINE, KIND_BLEND, KIND_LINE, KIND_STOP]
    u0 = np.array([1.0, 0.0, 0.0])
    d1 = PATH[2] - PATH[1]
    u1 = d1 / np.linalg.norm(d1)
    theta = math.acos(float(u0 @ u1))
    assert pc.theta[2] == pytest.approx(theta) and pc.length[2] == 6.0
    assert pc.k1[2] == pytest.approx(4.0 * theta / 36.0) and pc.kappa_max[2] == pytest.approx(2.0 * theta / 6.0)
    assert pc.k1[[0, 1, 3, 4]].tolist() == [0.0] * 4 and pc.kappa_max[[0, 1, 3, 4]].tolist() == [0.0] * 4
    # the blend's normal: in the legs' plane, perpendicular to the incoming leg, towards the turn
    n = u1 - (u1 @ u0) * u0
    assert pc.e2[2] == pytest.approx(n / np.linalg.norm(n))
    assert pc.s0.tolist() == pytest.approx([0.0, 0.0, pc.length[1], pc.length[1] + 6.0,
                                            pc.length[1] + 6.0 + pc.length[3]])
    # the lines end where the blend's tangents begin (same distance before and after the vertex)
    t_in = 20.0 - pc.length[1]
    assert pc.p0[2] == pytest.approx(PATH[1] - t_in * u0)
    assert pc.end[2] == pytest.approx(PATH[1] + t_in * u1)
    assert pc.length[3] == pytest.approx(np.linalg.norm(d1) - t_in)


def _diff(f, s: np.ndarray, h: float = 1e-4) -> np.ndarray:  # type: ignore[no-untyped-def]
    return (f(s + h) - f(s - h)) / (2.0 * h)


@pytest.mark.parametrize("which", ["tan", "curv", "dcurv"])
def test_each_output_is_the_s_derivative_of_the_one_before(which: str) -> None:
    pc = _pieces()
    b = pc.s0[2]
    s = np.concatenate([np.linspace(1.0, b - 0.01, 7), np.linspace(b + 0.01, b + 2.99, 9),
                        np.linspace(b + 3.01, b + 5.99, 9), np.linspace(b + 6.01, pc.total_length_m - 1.0, 5)])
    idx = np.searchsorted(pc.s0, s, side="right") - 1   # pin the piece so the differences stay in it
    out = {k: (lambda k: lambda x: pc.evaluate(x, idx)[k])(k) for k in range(4)}
    k = {"tan": 1, "curv": 2, "dcurv": 3}[which]
    assert out[k](s) == pytest.approx(_diff(out[k - 1], s), abs=2e-5)


def test_the_tangent_is_unit_and_turns_from_the_incoming_to_the_outgoing_leg() -> None:
    pc = _pieces()
    b = pc.s0[2]
    s = np.linspace(b, b + 6.0, 61)
    pos, tan, curv, _ = pc.evaluate(s)
    assert np.linalg.norm(tan, axis=1) == pytest.approx(np.ones(61))
    assert tan[0] == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)
    assert tan[-1] == pytest.approx(pc.e1[3], abs=1e-9)
    assert pos[0] == pytest.approx(pc.p0[2]) and pos[-1] == pytest.approx(pc.end[2], abs=1e-9)
    # curvature towards the inside of the turn, largest (2 theta / L) in the middle, zero at the ends
    kappa = np.linalg.norm(curv, axis=1)
    assert kappa[30] == pytest.approx(pc.kappa_max[2]) and kappa[0] == 0.0
    assert kappa[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(curv[1:-1] @ pc.e2[2] > 0.0)
    assert kappa[:31] == pytest.approx(pc.k1[2] * (s[:31] - b))
    assert kappa[30:] == pytest.approx(pc.k1[2] * (b + 6.0 - s[30:]), abs=1e-12)


def test_lines_are_straight_with_no_curvature() -> None:
    pc = _pieces()
    s = np.array([0.5, 5.0, pc.s0[3] + 0.5, pc.total_length_m - 0.5])
    pos, tan, curv, dcurv = pc.evaluate(s)
    assert tan[:2] == pytest.approx(np.tile([1.0, 0.0, 0.0], (2, 1)))
    assert pos[1] == pytest.approx([5.0, 0.0, -10.0])
    assert np.all(curv == 0.0) and np.all(dcurv == 0.0)


def test_s_outside_the_path_is_clipped_to_its_ends() -> None:
    pc = _pieces()
    pos, tan, _, _ = pc.evaluate(np.array([-3.0, 0.0, pc.total_length_m, pc.total_length_m + 7.0]))
    assert pos[0] == pytest.approx(PATH[0]) and pos[1] == pytest.approx(PATH[0])
    assert pos[2] == pytest.approx(PATH[2]) and pos[3] == pytest.approx(PATH[2])
    assert tan[3] == pytest.approx(pc.e1[-1])


def test_a_stop_corner_and_the_pinned_piece_at_its_vertex() -> None:
    pc = _pieces(stop_deg=30.0)                          # 60 deg >= 30: the corner is a stop
    assert list(pc.kind) == [KIND_STOP, KIND_LINE, KIND_STOP, KIND_LINE, KIND_STOP]
    assert pc.length[1] == pytest.approx(20.0) and pc.length[2] == 0.0
    s = np.array([20.0, 20.0])
    # looked up, s = 20 is the next line's start (after the stop); pinned to the incoming line it
    # still faces north: a vehicle braking onto the vertex keeps its heading
    _, tan_free, _, _ = pc.evaluate(s)
    _, tan_pinned, _, _ = pc.evaluate(s, np.array([1, 1]))
    assert tan_free[0] == pytest.approx(pc.e1[3]) and tan_pinned[0] == pytest.approx([1.0, 0.0, 0.0])
    # pinned to a piece, an s past its end (or before its start) stays on the piece's end points:
    # rounding in the profile never moves the setpoint beyond the vertex
    pos, _, _, _ = pc.evaluate(np.array([20.3, 25.0]), np.array([1, 3]))
    assert pos[0] == pytest.approx(PATH[1]) and pos[1] == pytest.approx(PATH[1] + 5.0 * pc.e1[3])
    pos, _, _, _ = pc.evaluate(np.array([19.0]), np.array([3]))
    assert pos[0] == pytest.approx(PATH[1])


def test_a_blend_is_shortened_to_half_the_shorter_leg() -> None:
    short = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 30.0, 0.0]])
    pc = _pieces(blend_m=50.0, path=short)
    # the tangent length is half the 4 m leg (not the 50 m asked): 2 m of line, then the blend
    assert pc.length[1] == pytest.approx(2.0) and pc.length[2] < 50.0
    assert pc.p0[2] == pytest.approx([2.0, 0.0, 0.0])
    assert pc.end[2] == pytest.approx([4.0, 2.0, 0.0])


def test_collinear_vertices_are_merged_into_one_line() -> None:
    path = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [7.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    pc = _pieces(path=path)
    assert list(pc.kind) == [KIND_STOP, KIND_LINE, KIND_STOP] and pc.length[1] == pytest.approx(10.0)
