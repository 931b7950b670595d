"""PNG plot of a coverage plan: parcels and holes, no-fly areas, cells, lanes, turns, captures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath
from shapely import Polygon

from bambi_fw.coverage.decompose import polygons
from bambi_fw.coverage.planner import CoveragePath, frame_polygons


def _patch(poly: Polygon, **kw: object) -> PathPatch:
    verts, codes = [], []
    for ring in [poly.exterior, *poly.interiors]:
        xy = np.asarray(ring.coords)
        verts.extend(xy.tolist())
        codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(xy) - 2) + [MplPath.CLOSEPOLY])
    return PathPatch(MplPath(verts, codes), **kw)  # type: ignore[arg-type]


def plot_coverage(path: CoveragePath, out_png: str | Path, title: str = "") -> Path:
    """Top view (east right, north up, metres about the origin)."""
    fig = Figure(figsize=(8, 7), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    first = True
    for p in polygons(path.field_en):
        ax.add_patch(_patch(p, fc="#cfe8c4", ec="#3c7a2e", lw=1.5, label="field (holes white)" if first else None))
        first = False
    for k, c in enumerate(path.cells_en):
        for p in polygons(c):
            ax.add_patch(_patch(p, fc="none", ec="#8e6c00", lw=0.8, ls="--", label="cells" if k == 0 else None))
    for k, p in enumerate(polygons(path.nofly_en)):
        ax.add_patch(_patch(p, fc="#e74c3c", alpha=0.35, ec="#a93226", label="no-fly + margin" if k == 0 else None))
    if len(path.captures_en):
        for f in frame_polygons(path.captures_en, path.capture_heading_deg, path.footprint_length_m, path.swath_width_m):
            ax.add_patch(_patch(f, fc="#4a90d9", alpha=0.06, ec="none"))
    wp = path.waypoints_ned
    east, north = wp[:, 1], wp[:, 0]
    ax.plot(east, north, color="#777777", lw=0.7, label="transit / turns")
    for j, k in enumerate(np.nonzero(path.segment_is_lane)[0]):
        ax.plot(east[k : k + 2], north[k : k + 2], color="#1f4e8c", lw=1.8, label="lanes" if j == 0 else None)
    if len(path.captures_en):
        ax.plot(path.captures_en[:, 0], path.captures_en[:, 1], ".", color="#c0392b", ms=2.5, label="captures")
    ax.plot([0.0], [0.0], marker="^", color="#c0392b", ms=9, ls="none", label="home")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax.set_title(
        title
        or f"{path.n_lanes} lanes in {len(path.cells_en)} cells, {len(path.captures_en)} captures, coverage "
        f"{100 * path.coverage_share:.1f} %, {path.length_m:.0f} m",
        fontsize=9,
    )
    ax.autoscale_view()
    fig.tight_layout()
    out = Path(out_png)
    fig.savefig(out)
    return out
