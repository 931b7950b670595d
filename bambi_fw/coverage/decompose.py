"""Boustrophedon cell decomposition in the lane frame (x along the lanes, y across them).

A sweep line parallel to the lanes moves across them (in y). Between two consecutive vertex
heights the region is a set of disjoint trapezoids (slabs). Neighbouring trapezoids merge into
one cell unless the connectivity of the sweep line changes there (a critical point: a split or
a join, at a hole, a concave notch or the prongs of a comb). So every cell is y-monotone: each
lane (a line y = const) crosses it in one interval, and lanes never leave the cell over a gap.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely import MultiPolygon, Polygon, box
from shapely.geometry.base import BaseGeometry


def polygons(g: BaseGeometry) -> list[Polygon]:
    """The non-empty polygons of a (multi)polygon or geometry collection."""
    if g.is_empty:
        return []
    if isinstance(g, Polygon):
        return [g]
    return [p for p in getattr(g, "geoms", []) if isinstance(p, Polygon) and not p.is_empty]


def _vertex_heights(region: Polygon | MultiPolygon) -> np.ndarray:
    ys = []
    for p in polygons(region):
        ys.append(np.asarray(p.exterior.coords)[:, 1])
        ys.extend(np.asarray(r.coords)[:, 1] for r in p.interiors)
    return np.concatenate(ys) if ys else np.zeros(0)


def boustrophedon_cells(region: Polygon | MultiPolygon, merge_tol_m: float = 1e-3) -> list[Polygon]:
    """Cells of ``region`` (lane frame), each crossed by any line y = const in one interval.

    Args:
        region: the area to cover, lane frame, metres (may have holes and several parts).
        merge_tol_m: vertex heights closer than this are one sweep event, metres.

    Returns:
        The cells, ordered by their lowest y, then x.
    """
    if region.is_empty or region.area <= 0.0:
        return []
    # Snap to a millimetre grid: vertices that differ by rounding (lon/lat round trips) must be
    # one sweep event, or a slab boundary leaves hair-thin spikes along an edge.
    region = shapely.set_precision(region, merge_tol_m)
    ys = np.unique(_vertex_heights(region))
    events = [float(ys[0])]
    for y in ys[1:]:
        if y - events[-1] > merge_tol_m:
            events.append(float(y))
    events[-1] = float(ys[-1])
    x0, _, x1, _ = region.bounds
    slabs: list[list[Polygon]] = []
    for lo, hi in zip(events[:-1], events[1:]):
        cut = shapely.set_precision(region.intersection(box(x0 - 1.0, lo, x1 + 1.0, hi)), merge_tol_m)
        slabs.append([p for p in polygons(cut) if p.area > merge_tol_m])

    # Union-find over (slab, piece); merge across a slab boundary when the link is one-to-one.
    ids: dict[tuple[int, int], int] = {}
    for k, pieces in enumerate(slabs):
        for j in range(len(pieces)):
            ids[(k, j)] = len(ids)
    parent = list(range(len(ids)))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    eps = max(merge_tol_m, 1e-6)
    for k in range(len(slabs) - 1):
        lower, upper = slabs[k], slabs[k + 1]
        if not lower or not upper:
            continue
        links: list[tuple[int, int]] = []
        for i, p in enumerate(lower):
            for j, q in enumerate(upper):
                if p.bounds[2] < q.bounds[0] or q.bounds[2] < p.bounds[0]:
                    continue
                if p.intersection(q).length > eps:
                    links.append((i, j))
        up_count = np.bincount([i for i, _ in links], minlength=len(lower))
        down_count = np.bincount([j for _, j in links], minlength=len(upper))
        for i, j in links:
            if up_count[i] == 1 and down_count[j] == 1:
                parent[find(ids[(k, i)])] = find(ids[(k + 1, j)])

    groups: dict[int, list[Polygon]] = {}
    for (k, j), n in ids.items():
        groups.setdefault(find(n), []).append(slabs[k][j])
    cells = []
    for pieces in groups.values():
        cell = shapely.union_all(pieces)
        # Rounding can leave hair-thin seams between trapezoids; a zero buffer closes them.
        cell = cell.buffer(0)
        cells.extend(polygons(cell) if not isinstance(cell, Polygon) else [cell])
    cells.sort(key=lambda c: (round(c.bounds[1], 6), c.bounds[0]))
    return cells
