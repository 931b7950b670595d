"""Curvature-continuous geometry for the feasible generator: lines, corner blends and stops.

Every polyline vertex becomes one of
  * a *blend*: a symmetric pair of clothoids (curvature rising linearly from 0 to a peak and
    back), lying in the plane of the two adjacent segments. Curvature is continuous, so a
    vehicle can fly it at constant speed with bounded acceleration and jerk;
  * a *stop*: the vehicle comes to rest exactly on the vertex (sharp corners, reversals);
  * nothing, where the direction does not change.
The straight remainders of the segments are lines. Blends only use up to half of each adjacent
segment, so every line next to a stop keeps a positive length for braking.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.special import fresnel

FloatArray = NDArray[np.float64]

KIND_LINE = 0
KIND_BLEND = 1
KIND_STOP = 2


#: a direction (unit vector or leg, NED) whose horizontal part is shorter than this has no
#: heading: it is vertical
VERTICAL_M = 1e-9


def is_vertical(d_ned: FloatArray) -> bool:
    """True when ``d_ned`` has no horizontal part to take a heading from (see VERTICAL_M)."""
    return math.hypot(float(d_ned[0]), float(d_ned[1])) < VERTICAL_M


def _clothoid_xy(sigma: FloatArray, k1: float) -> tuple[FloatArray, FloatArray]:
    """Plane coordinates of a clothoid from the origin, heading +x, curvature k1*sigma (left)."""
    scale = math.sqrt(math.pi / k1)
    s_f, c_f = fresnel(sigma / scale)
    return scale * c_f, scale * s_f


@lru_cache(maxsize=4096)
def _unit_blend(theta: float) -> tuple[float, float, float]:
    """For a blend of length 1 turning by theta: (end_x, end_y, tangent_length)."""
    k1 = 4.0 * theta  # curvature slope of a unit-length blend: peak 2*theta at sigma = 1/2
    xa, ya = _clothoid_xy(np.array([0.5]), k1)
    xh, yh = float(xa[0]), float(ya[0])
    c, s = math.cos(theta), math.sin(theta)
    ex = xh + (xh * c + yh * s)
    ey = yh + (xh * s - yh * c)
    return ex, ey, ey / s


def blend_tangent_length_per_m(theta_rad: float) -> float:
    """Distance from the vertex to the blend start, per metre of blend length."""
    return _unit_blend(float(theta_rad))[2]


@dataclass(frozen=True)
class Pieces:
    """Piecewise geometry along arc length s (metres from the path start).

    Arrays are per piece: ``kind`` (KIND_LINE/BLEND/STOP), ``s0`` start, ``length``,
    ``p0`` (K,3) start point, ``e1`` (K,3) start tangent, ``e2`` (K,3) in-plane normal towards
    the turn, and for blends ``theta`` (turn angle, rad), ``k1`` (curvature slope, 1/m^2),
    ``kappa_max`` (peak curvature, 1/m), ``end`` (K,3) end point.
    """

    kind: NDArray[np.int64]
    s0: FloatArray
    length: FloatArray
    p0: FloatArray
    e1: FloatArray
    e2: FloatArray
    theta: FloatArray
    k1: FloatArray
    kappa_max: FloatArray
    end: FloatArray

    @property
    def total_length_m(self) -> float:
        return float(self.s0[-1] + self.length[-1])

    def evaluate(
        self, s: FloatArray, piece: NDArray[np.int64] | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """At arc lengths s: position, unit tangent, curvature vector kappa*n and its s-derivative.

        ``piece`` pins each s to a piece (the profile knows which zone it is in); without it the
        piece is looked up from s. Pinning matters at stops: a rounding error of 1e-12 m past
        the vertex must not flip the tangent while the vehicle is still braking.
        """
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.total_length_m)
        if piece is None:
            # The last piece starting at or before s: a zero-length piece (stop, empty line) is
            # followed by one with the same start, so only the final stop is picked, at s = end.
            idx = np.searchsorted(self.s0, s, side="right") - 1
            idx = np.clip(idx, 0, len(self.s0) - 1)
        else:
            idx = np.asarray(piece, dtype=np.int64)
        sig = np.clip(s - self.s0[idx], 0.0, self.length[idx])
        pos = self.p0[idx] + sig[:, None] * self.e1[idx]
        tan = self.e1[idx].copy()
        curv = np.zeros_like(pos)
        dcurv = np.zeros_like(pos)
        blend = self.kind[idx] == KIND_BLEND
        if np.any(blend):
            b = idx[blend]
            sg = sig[blend]
            L = self.length[b]
            k1 = self.k1[b]
            th = self.theta[b]
            first = sg <= L / 2.0
            tau = np.where(first, sg, L - sg)
            scale = np.sqrt(np.pi / k1)
            s_f, c_f = fresnel(tau / scale)
            x, y = scale * c_f, scale * s_f
            ex, ey = self._blend_end_xy(b)
            ct, st = np.cos(th), np.sin(th)
            # Second half: P(L - tau) = E - R(theta) (x, -y).
            px = np.where(first, x, ex - (x * ct + y * st))
            py = np.where(first, y, ey - (x * st - y * ct))
            phi = np.where(first, 0.5 * k1 * tau**2, th - 0.5 * k1 * tau**2)
            kappa = k1 * tau
            dkappa = np.where(first, k1, -k1)
            e1, e2 = self.e1[b], self.e2[b]
            cphi, sphi = np.cos(phi), np.sin(phi)
            t_vec = cphi[:, None] * e1 + sphi[:, None] * e2
            n_vec = -sphi[:, None] * e1 + cphi[:, None] * e2
            pos[blend] = self.p0[b] + px[:, None] * e1 + py[:, None] * e2
            tan[blend] = t_vec
            curv[blend] = kappa[:, None] * n_vec
            # d(kappa n)/ds = kappa' n - kappa^2 t for a planar curve.
            dcurv[blend] = dkappa[:, None] * n_vec - (kappa**2)[:, None] * t_vec
        return pos, tan, curv, dcurv

    def _blend_end_xy(self, b: NDArray[np.int64]) -> tuple[FloatArray, FloatArray]:
        d = self.end[b] - self.p0[b]
        return np.einsum("ij,ij->i", d, self.e1[b]), np.einsum("ij,ij->i", d, self.e2[b])


def build_pieces(
    path: FloatArray,
    stop_angle_rad: float,
    blend_length_m: Callable[[float], float],
    stop_next_to_vertical: bool = False,
) -> Pieces:
    """Turn a deduplicated (N, 3) polyline into lines, blends and stops.

    Args:
        path: (N, 3) polyline without repeated points, metres.
        stop_angle_rad: vertices turning by at least this angle become stops.
        blend_length_m: desired blend length for a turn angle (before it is shortened to fit).
        stop_next_to_vertical: vertices next to a vertical segment (horizontal extent below
            VERTICAL_M) become stops too: a vertical leg has no heading, so a yaw that follows
            the travel direction can only turn to the next leg's at rest.
    """
    seg = np.diff(path, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    u = seg / seg_len[:, None]
    # Merge collinear vertices: a line split in two could not host one long braking phase.
    turning = np.einsum("ij,ij->i", u[:-1], u[1:]) < 1.0 - 1e-14
    keep = np.concatenate([[0], np.nonzero(turning)[0] + 1, [len(path) - 1]])
    pts = path[keep]
    seg = np.diff(pts, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    u = seg / seg_len[:, None]
    nv = len(pts)
    kind_v = np.full(nv, KIND_STOP)  # end points are stops (rest at start and end)
    theta_v = np.zeros(nv)
    for v in range(1, nv - 1):
        cosang = float(np.clip(np.dot(u[v - 1], u[v]), -1.0, 1.0))
        theta_v[v] = math.acos(cosang)
        vertical = stop_next_to_vertical and (is_vertical(u[v - 1]) or is_vertical(u[v]))
        kind_v[v] = KIND_STOP if theta_v[v] >= stop_angle_rad or vertical else KIND_BLEND
    # Tangent length of each blend, limited to half of each adjacent segment.
    tlen = np.zeros(nv)
    blen = np.zeros(nv)
    for v in range(1, nv - 1):
        if kind_v[v] != KIND_BLEND:
            continue
        th = theta_v[v]
        c = blend_tangent_length_per_m(th)
        avail = 0.5 * min(seg_len[v - 1], seg_len[v])
        L = min(blend_length_m(th), avail / c)
        blen[v] = L
        tlen[v] = c * L

    kinds: list[int] = []
    p0s: list[FloatArray] = []
    e1s: list[FloatArray] = []
    e2s: list[FloatArray] = []
    lens: list[float] = []
    thetas: list[float] = []
    ends: list[FloatArray] = []
    zero3 = np.zeros(3)

    def add(kind: int, p0: FloatArray, e1: FloatArray, e2: FloatArray, length: float,
            theta: float, end: FloatArray) -> None:
        kinds.append(kind)
        p0s.append(p0)
        e1s.append(e1)
        e2s.append(e2)
        lens.append(length)
        thetas.append(theta)
        ends.append(end)

    add(KIND_STOP, pts[0], u[0], zero3, 0.0, 0.0, pts[0])
    for k in range(nv - 1):
        start = pts[k] + tlen[k] * u[k]
        stop = pts[k + 1] - tlen[k + 1] * u[k]
        rest = seg_len[k] - tlen[k] - tlen[k + 1]
        # Two blends sharing a segment leave rounding dust (1e-17 m), not a line to brake on.
        rest = rest if rest > 1e-9 * seg_len[k] else 0.0
        add(KIND_LINE, start, u[k], zero3, rest, 0.0, stop)
        v = k + 1
        if v == nv - 1:
            break
        if kind_v[v] == KIND_STOP:
            add(KIND_STOP, pts[v], u[v], zero3, 0.0, 0.0, pts[v])
        else:
            normal = u[v] - np.dot(u[v], u[k]) * u[k]
            normal /= np.linalg.norm(normal)
            end = pts[v] + tlen[v] * u[v]
            add(KIND_BLEND, stop, u[k], normal, blen[v], theta_v[v], end)
    add(KIND_STOP, pts[-1], u[-1], zero3, 0.0, 0.0, pts[-1])

    length = np.asarray(lens)
    s0 = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    theta = np.asarray(thetas)
    with np.errstate(divide="ignore", invalid="ignore"):
        k1 = np.where(length > 0, 4.0 * theta / length**2, 0.0)
        kappa_max = np.where(length > 0, 2.0 * theta / length, 0.0)
    kind = np.asarray(kinds, dtype=np.int64)
    k1 = np.where(kind == KIND_BLEND, k1, 0.0)
    kappa_max = np.where(kind == KIND_BLEND, kappa_max, 0.0)
    return Pieces(
        kind=kind,
        s0=s0,
        length=length,
        p0=np.asarray(p0s),
        e1=np.asarray(e1s),
        e2=np.asarray(e2s),
        theta=theta,
        k1=k1,
        kappa_max=kappa_max,
        end=np.asarray(ends),
    )

