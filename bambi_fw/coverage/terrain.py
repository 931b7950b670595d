"""Terrain following from a DEM (GeoTIFF through rasterio; ``pip install bambi_fw[terrain]``).

The path is resampled every ``step_m`` along its ground track. The ground height g(s) comes from
the DEM (bilinear, in the DEM's own CRS through pyproj), relative to the ground at home. The
flight height z(s) is the lowest profile with z >= g + AGL whose slope |dz/ds| stays within
max_climb / speed (a forward pass limits descents, a backward pass climbs early enough). Where
that profile rises more than ``agl_tol_m`` above the nominal AGL (a valley after a steep
ridge), the plan carries a warning with the worst place. Points are then dropped where linear
interpolation keeps z within ``agl_tol_m / 4``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.planner import CoveragePath

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Dem:
    """A terrain model: heights (m) on a regular grid with an affine transform and a CRS.

    Attributes:
        heights_m: (rows, cols) heights, metres; NaN where the file has no data.
        transform: rasterio/affine Affine from (col, row) to CRS (x, y).
        crs_wkt: the grid's coordinate reference system.
    """

    heights_m: FloatArray
    transform: object
    crs_wkt: str

    @classmethod
    def open(cls, file: str | Path) -> "Dem":
        """Read band 1 of a GeoTIFF."""
        try:
            import rasterio
        except ImportError as exc:
            raise CoverageInputError("--dem needs rasterio: pip install 'bambi_fw[terrain]'") from exc
        try:
            with rasterio.open(str(file)) as ds:
                h = ds.read(1).astype(np.float64)
                if ds.nodata is not None:
                    h[h == ds.nodata] = np.nan
                if ds.crs is None:
                    raise CoverageInputError(f"DEM {file} has no CRS; georeference it (EPSG code)")
                return cls(h, ds.transform, ds.crs.to_wkt())
        except rasterio.errors.RasterioIOError as exc:
            raise CoverageInputError(f"cannot read DEM {file}: {exc}") from exc

    def height_m(self, lat_deg: FloatArray, lon_deg: FloatArray) -> FloatArray:
        """Bilinear height at WGS84 points, metres; raises outside the grid or on no-data."""
        from pyproj import CRS, Transformer

        tr = Transformer.from_crs(CRS.from_epsg(4326), CRS.from_wkt(self.crs_wkt), always_xy=True)
        x, y = tr.transform(np.asarray(lon_deg, dtype=np.float64), np.asarray(lat_deg, dtype=np.float64))
        a, b, c0_, d, e, f = (float(v) for v in tuple(self.transform)[:6])  # type: ignore[arg-type]
        det = a * e - b * d
        dx, dy = np.asarray(x) - c0_, np.asarray(y) - f
        col, row = (e * dx - b * dy) / det, (-d * dx + a * dy) / det
        # Pixel-is-area: centres at +0.5.
        c, r = np.asarray(col) - 0.5, np.asarray(row) - 0.5
        rows, cols = self.heights_m.shape
        if np.any(c < 0) or np.any(r < 0) or np.any(c > cols - 1) or np.any(r > rows - 1):
            k = int(np.argmax((c < 0) | (r < 0) | (c > cols - 1) | (r > rows - 1)))
            raise CoverageInputError(
                f"the path leaves the DEM at {np.ravel(lat_deg)[k]:.6f}N {np.ravel(lon_deg)[k]:.6f}E; "
                "give a DEM that covers the field, home and the turns"
            )
        c0, r0 = np.floor(c).astype(int), np.floor(r).astype(int)
        c1, r1 = np.minimum(c0 + 1, cols - 1), np.minimum(r0 + 1, rows - 1)
        fc, fr = c - c0, r - r0
        h = self.heights_m
        z = (h[r0, c0] * (1 - fc) * (1 - fr) + h[r0, c1] * fc * (1 - fr)
             + h[r1, c0] * (1 - fc) * fr + h[r1, c1] * fc * fr)
        if np.any(~np.isfinite(z)):
            k = int(np.argmax(~np.isfinite(z)))
            raise CoverageInputError(f"the DEM has no data at {np.ravel(lat_deg)[k]:.6f}N {np.ravel(lon_deg)[k]:.6f}E")
        return np.asarray(z, dtype=np.float64)


def slope_limited_profile(s_m: FloatArray, target_m: FloatArray, max_slope: float) -> FloatArray:
    """Lowest z(s) >= target with |dz/ds| <= max_slope (two passes of a max-plus cone)."""
    z = np.asarray(target_m, dtype=np.float64).copy()
    ds = np.diff(s_m)
    for k in range(1, len(z)):
        z[k] = max(z[k], z[k - 1] - max_slope * ds[k - 1])
    for k in range(len(z) - 2, -1, -1):
        z[k] = max(z[k], z[k + 1] - max_slope * ds[k])
    return z


def _keep_points(s: FloatArray, z: FloatArray, tol: float, must: NDArray[np.bool_]) -> NDArray[np.bool_]:
    keep = must.copy()
    keep[0] = keep[-1] = True
    stack = [(0, len(s) - 1)]
    idx = np.nonzero(keep)[0]
    stack = list(zip(idx[:-1], idx[1:]))
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        zi = np.interp(s[a + 1 : b], [s[a], s[b]], [z[a], z[b]])
        err = np.abs(zi - z[a + 1 : b])
        k = int(np.argmax(err))
        if err[k] > tol:
            m = a + 1 + k
            keep[m] = True
            stack += [(a, m), (m, b)]
    return keep


def follow_terrain(path: CoveragePath, dem: Dem, agl_tol_m: float = 3.0, max_climb_m_s: float = 2.0,
                   speed_m_s: float = 5.0, step_m: float = 5.0) -> CoveragePath:
    """``path`` with terrain-following altitudes (relative to the ground at home).

    Args:
        path: a flat plan; its AGL is kept nominal.
        dem: the terrain.
        agl_tol_m: allowed rise above the nominal AGL, metres; beyond it the plan warns.
        max_climb_m_s: climb and descent rate limit at ``speed_m_s``, m/s.
        speed_m_s: ground speed the rate limit is converted with, m/s.
        step_m: ground sampling step, metres.
    """
    for name, v in (("agl_tol_m", agl_tol_m), ("max_climb_m_s", max_climb_m_s), ("speed_m_s", speed_m_s), ("step_m", step_m)):
        if not (math.isfinite(v) and v > 0):
            raise CoverageInputError(f"{name}={v!r} must be a finite number > 0")
    en = path.waypoints_ned[:, [1, 0]]
    agl = float(np.median(path.altitude_agl_m))
    pts, flags, orig = [en[0]], [], [True]
    for k in range(len(en) - 1):
        a, b = en[k], en[k + 1]
        n = max(1, int(math.ceil(np.hypot(*(b - a)) / step_m)))
        for j in range(1, n + 1):
            pts.append(a + (b - a) * j / n)
            flags.append(bool(path.segment_is_lane[k]))
            orig.append(j == n)
    p = np.asarray(pts)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    lat, lon, _ = path.origin.from_enu(np.column_stack([p, np.zeros(len(p))]))
    home = dem.height_m(np.array([path.origin.origin_lat_deg]), np.array([path.origin.origin_lon_deg]))[0]
    g = dem.height_m(lat, lon) - home
    z = slope_limited_profile(s, g + agl, max_climb_m_s / speed_m_s)
    over = z - g - agl
    warnings = list(path.warnings)
    if np.max(over) > agl_tol_m:
        k = int(np.argmax(over))
        warnings.append(
            f"terrain: the climb-rate limit keeps the vehicle up to {np.max(over):.1f} m above the nominal "
            f"{agl:.0f} m AGL (tolerance {agl_tol_m:g} m) near {np.ravel(lat)[k]:.6f}N {np.ravel(lon)[k]:.6f}E; "
            "raise --max-climb or fly slower"
        )
    # Drop resampled points the altitude profile does not need (original vertices stay).
    seg_flags = np.asarray(flags, dtype=bool)
    must = np.asarray(orig, dtype=bool)
    must[1:] |= np.r_[seg_flags[1:] != seg_flags[:-1], False]
    keep = _keep_points(s, z, agl_tol_m / 4.0, must)
    kept = np.nonzero(keep)[0]
    new_flags = np.array([seg_flags[a] for a in kept[:-1]], dtype=bool)
    ned = np.column_stack([p[kept, 1], p[kept, 0], -z[kept]])
    stats = dict(path.stats)
    stats.update({"terrain_relief_m": float(np.ptp(g)), "agl_min_m": float(np.min(z - g)),
                  "agl_max_m": float(np.max(z - g)), "max_slope": float(np.max(np.abs(np.diff(z) / np.maximum(np.diff(s), 1e-9))))})
    return replace(path, waypoints_ned=ned, altitude_agl_m=(z - g)[kept], terrain_m=g[kept],
                   segment_is_lane=new_flags, stats=stats, warnings=tuple(warnings))
