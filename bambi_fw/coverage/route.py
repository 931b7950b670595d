"""Visiting order of the cells and transit legs around no-fly areas.

Each cell can be flown in four ways (start on its first or last lane, first lane in +x or -x);
the way fixes where the cell is entered and left. The order and the ways together are a small
generalised travelling-salesman problem on Euclidean transit distances, from home back to home:
  * up to :data:`EXACT_MAX_CELLS` cells: Held-Karp dynamic programming over (visited set, last
    cell, its way), exact;
  * more cells: nearest-neighbour start, then 2-opt on the cell order, where every candidate
    order gets its best ways by a Viterbi pass (4 states per cell).
Transit legs that would cross a no-fly area follow the shortest path of the visibility graph of
that area's vertices (Dijkstra, scipy).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray
from shapely import LineString, Point
from shapely.geometry.base import BaseGeometry
from shapely.prepared import prep

FloatArray = NDArray[np.float64]
EXACT_MAX_CELLS = 10


def order_cells(
    entries: FloatArray, exits: FloatArray, start: FloatArray | None, end: FloatArray | None,
    exact_max_cells: int = EXACT_MAX_CELLS,
) -> tuple[list[int], list[int], float]:
    """Best cell order and way per cell.

    Args:
        entries: (n, 4, 2) entry point of each cell for each way, metres.
        exits: (n, 4, 2) exit point of each cell for each way, metres.
        start: where the vehicle comes from (home), or None for a free start.
        end: where it goes afterwards (home), or None for a free end.
        exact_max_cells: up to this many cells Held-Karp, beyond it 2-opt.

    Returns:
        (order, ways, transit length in metres).
    """
    n = entries.shape[0]
    if n == 0:
        return [], [], 0.0
    # D[i, a, j, b]: from the exit of cell i flown way a to the entry of cell j flown way b.
    d = np.linalg.norm(exits[:, :, None, None, :] - entries[None, None, :, :, :], axis=-1)
    s = np.zeros((n, 4)) if start is None else np.linalg.norm(entries - start, axis=-1)
    e = np.zeros((n, 4)) if end is None else np.linalg.norm(exits - end, axis=-1)
    if n <= exact_max_cells:
        return _held_karp(d, s, e)
    return _two_opt(d, s, e)


def _held_karp(d: FloatArray, s: FloatArray, e: FloatArray) -> tuple[list[int], list[int], float]:
    n = s.shape[0]
    full = (1 << n) - 1
    inf = math.inf
    cost = np.full((1 << n, n, 4), inf)
    back = np.full((1 << n, n, 4, 2), -1, dtype=np.int64)
    for j in range(n):
        cost[1 << j, j] = s[j]
    for mask in range(1, full + 1):
        cm = cost[mask]
        if not np.isfinite(cm).any():
            continue
        members = [i for i in range(n) if mask >> i & 1]
        for j in range(n):
            if mask >> j & 1:
                continue
            # best over (i in mask, way a) of cost + D[i, a, j, b], for each way b of j
            cand = cm[members][:, :, None] + d[members, :, j, :]  # (m, 4, 4)
            flat = cand.reshape(-1, 4)
            arg = np.argmin(flat, axis=0)
            best = flat[arg, np.arange(4)]
            nm = mask | (1 << j)
            better = best < cost[nm, j]
            if np.any(better):
                cost[nm, j] = np.where(better, best, cost[nm, j])
                bi = np.asarray(members)[arg // 4]
                ba = arg % 4
                back[nm, j][better] = np.column_stack([bi, ba])[better]
    total = cost[full] + e
    j, b = np.unravel_index(int(np.argmin(total)), total.shape)
    best_total = float(total[j, b])
    order, ways = [], []
    mask = full
    j, b = int(j), int(b)
    while j >= 0:
        order.append(j)
        ways.append(b)
        pj, pb = back[mask, j, b]
        mask &= ~(1 << j)
        j, b = int(pj), int(pb)
        if mask == 0:
            break
    return order[::-1], ways[::-1], best_total


def _viterbi(seq: list[int], d: FloatArray, s: FloatArray, e: FloatArray) -> tuple[float, list[int]]:
    v = s[seq[0]].copy()
    backs = []
    for a, b in zip(seq[:-1], seq[1:]):
        m = v[:, None] + d[a, :, b, :]
        backs.append(np.argmin(m, axis=0))
        v = m.min(axis=0)
    v = v + e[seq[-1]]
    w = int(np.argmin(v))
    ways = [w]
    for bk in reversed(backs):
        w = int(bk[w])
        ways.append(w)
    return float(v.min()), ways[::-1]


def _two_opt(d: FloatArray, s: FloatArray, e: FloatArray) -> tuple[list[int], list[int], float]:
    n = s.shape[0]
    # Nearest neighbour on the best way-to-way distance between cells.
    dm = d.min(axis=(1, 3))
    left = set(range(n))
    cur = int(np.argmin(s.min(axis=1)))
    seq = [cur]
    left.remove(cur)
    while left:
        nxt = min(left, key=lambda j: dm[cur, j])
        seq.append(nxt)
        left.remove(nxt)
        cur = nxt
    best, ways = _viterbi(seq, d, s, e)
    improved = True
    sweeps = 0
    while improved and sweeps < 50:
        improved = False
        sweeps += 1
        for i, k in itertools.combinations(range(n), 2):
            cand = seq[:i] + seq[i : k + 1][::-1] + seq[k + 1 :]
            c, w = _viterbi(cand, d, s, e)
            if c < best - 1e-9:
                best, seq, ways, improved = c, cand, w, True
    return seq, ways, best


class TransitRouter:
    """Shortest legs between points that keep out of ``nofly`` (visibility graph + Dijkstra)."""

    def __init__(self, nofly: BaseGeometry | None, clearance_m: float = 1.0) -> None:
        self.active = nofly is not None and not nofly.is_empty
        if not self.active:
            return
        assert nofly is not None
        self.core = prep(nofly.buffer(-1e-3))
        halo = nofly.buffer(clearance_m, join_style="mitre", mitre_limit=2.0).simplify(0.1)
        nodes = []
        for g in getattr(halo, "geoms", [halo]):
            nodes.extend(np.asarray(g.exterior.coords)[:-1])
        self.nodes = np.asarray(nodes, dtype=np.float64).reshape(-1, 2)
        self.nofly = nofly
        m = len(self.nodes)
        self.adj = np.full((m, m), np.inf)
        for i in range(m):
            for j in range(i + 1, m):
                if self._visible(self.nodes[i], self.nodes[j]):
                    self.adj[i, j] = self.adj[j, i] = float(np.hypot(*(self.nodes[i] - self.nodes[j])))

    def _visible(self, a: FloatArray, b: FloatArray) -> bool:
        if np.allclose(a, b):
            return True
        return not self.core.intersects(LineString([a, b]))

    def blocked(self, a: FloatArray, b: FloatArray) -> bool:
        """True if the straight leg from a to b enters the no-fly area."""
        return self.active and not self._visible(np.asarray(a), np.asarray(b))

    def inside(self, p: FloatArray) -> bool:
        """True if p lies in the no-fly area."""
        return self.active and bool(self.nofly.contains(Point(p)))

    def route(self, a: FloatArray, b: FloatArray) -> list[FloatArray]:
        """Intermediate points of the shortest clear leg from a to b (empty if straight is clear)."""
        a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
        if not self.blocked(a, b):
            return []
        from scipy.sparse.csgraph import dijkstra

        m = len(self.nodes)
        g = np.full((m + 2, m + 2), np.inf)
        g[:m, :m] = self.adj
        for idx, p in ((m, a), (m + 1, b)):
            for i in range(m):
                if self._visible(p, self.nodes[i]):
                    g[idx, i] = g[i, idx] = float(np.hypot(*(p - self.nodes[i])))
        dense = np.where(np.isfinite(g), g, 0.0)
        dist, pred = dijkstra(dense, directed=False, indices=m, return_predecessors=True)
        if not np.isfinite(dist[m + 1]):
            return []  # no clear way round; the caller reports the blocked leg
        out = []
        k = int(pred[m + 1])
        while k != m and k >= 0:
            out.append(self.nodes[k].copy())
            k = int(pred[k])
        return out[::-1]
