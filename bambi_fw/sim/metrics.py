"""Tracking and avoidance metrics (thesis eq. 2.8, cross-track error, clearance)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ErrorStats:
    """Mean, std, min, max of an error series, m (Table 2.3's four rows)."""

    mean_m: float
    std_m: float
    min_m: float
    max_m: float

    @classmethod
    def of(cls, e: ArrayLike) -> "ErrorStats":
        a = np.asarray(e, dtype=float)
        a = a[np.isfinite(a)]
        if a.size == 0:
            return cls(float("nan"), float("nan"), float("nan"), float("nan"))
        return cls(float(a.mean()), float(a.std()), float(a.min()), float(a.max()))

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def tracking_error_2d(pos_ned: ArrayLike, pos_sp_ned: ArrayLike) -> FloatArray:
    """Eq. 2.8: e(t) = sqrt(dx^2 + dy^2) between the position and the setpoint at the same time."""
    p = np.asarray(pos_ned, dtype=float)
    s = np.asarray(pos_sp_ned, dtype=float)
    return np.hypot(p[:, 0] - s[:, 0], p[:, 1] - s[:, 1])


def cross_track_error(points_ne: ArrayLike, path_ne: ArrayLike) -> FloatArray:
    """Horizontal distance from each point to the nearest segment of the polyline, m.

    Vectorised over segments in chunks so that a 200 s log against a 1000-vertex path fits.
    """
    p = np.asarray(points_ne, dtype=float)[:, :2]
    path = np.asarray(path_ne, dtype=float)[:, :2]
    a, b = path[:-1], path[1:]
    ab = b - a
    len2 = np.maximum((ab * ab).sum(1), 1e-12)
    out = np.empty(len(p))
    chunk = max(1, 2_000_000 // max(len(a), 1))
    for i in range(0, len(p), chunk):
        q = p[i:i + chunk, None, :]
        t = np.clip(((q - a) * ab).sum(-1) / len2, 0.0, 1.0)
        d = q - (a + t[..., None] * ab)
        out[i:i + chunk] = np.sqrt((d * d).sum(-1)).min(1)
    return out


def jsonable(obj: Any) -> Any:
    """Make numpy scalars/arrays and dataclasses JSON-serialisable (NaN -> None)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return None if not np.isfinite(f) else round(f, 6)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if hasattr(obj, "as_dict"):
        return jsonable(obj.as_dict())
    return obj
