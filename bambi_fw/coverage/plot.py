"""PNG plot of a coverage path over its field (matplotlib, Agg canvas, no global state)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as PolygonPatch

from bambi_fw.coverage.planner import CoveragePath


def plot_coverage(path: CoveragePath, out_png: str | Path, title: str = "") -> Path:
    """Top view (east right, north up, metres about the origin) of field, swaths and path."""
    fig = Figure(figsize=(8, 7), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    if not path.field_en.is_empty:
        ring = np.asarray(path.field_en.exterior.coords)
        ax.add_patch(PolygonPatch(ring, closed=True, fc="#cfe8c4", ec="#3c7a2e", lw=1.5, label="field"))
    wp = path.waypoints_ned
    east, north = wp[:, 1], wp[:, 0]
    half = path.swath_width_m / 2.0
    for k in np.nonzero(path.segment_is_lane)[0]:
        d = np.array([east[k + 1] - east[k], north[k + 1] - north[k]])
        n = float(np.hypot(*d))
        if n <= 0:
            continue
        u = d / n
        w = np.array([u[1], -u[0]]) * half
        ext = u * path.footprint_length_m / 2.0
        a = np.array([east[k], north[k]]) - ext
        b = np.array([east[k + 1], north[k + 1]]) + ext
        quad = np.array([a + w, b + w, b - w, a - w])
        ax.add_patch(PolygonPatch(quad, closed=True, fc="#4a90d9", alpha=0.12, ec="none"))
    ax.plot(east, north, color="#555555", lw=0.8, label="path")
    for k in np.nonzero(path.segment_is_lane)[0]:
        ax.plot(east[k : k + 2], north[k : k + 2], color="#1f4e8c", lw=1.8)
    ax.plot([0.0], [0.0], marker="^", color="#c0392b", ms=9, ls="none", label="origin / home")
    ax.plot(east[:1], north[:1], marker="o", color="#1f4e8c", ms=5, ls="none")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(
        title
        or f"{path.n_lanes} lanes at {path.lane_heading_deg:.0f} deg, spacing "
        f"{path.lane_spacing_m:.1f} m, coverage {100 * path.coverage_share:.1f} %, "
        f"{path.length_m:.0f} m",
        fontsize=9,
    )
    ax.autoscale_view()
    fig.tight_layout()
    out = Path(out_png)
    fig.savefig(out)
    return out
