"""Field boundaries: a WGS84 polygon read from GeoJSON or KML (as the original's pykml reader)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from shapely import Polygon
from shapely.validation import explain_validity

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.geo import LocalTangentPlane

FloatArray = NDArray[np.float64]

SAMPLE_FIELD_GEOJSON = "sample_field.geojson"
SAMPLE_FIELD_KML = "sample-border-1.kml"


@dataclass(frozen=True)
class Field:
    """A field boundary in WGS84.

    Attributes:
        lonlat_deg: (N, 3) exterior ring as (lon_deg, lat_deg, alt_m), not closed (the first
            vertex is not repeated). Altitude is whatever the file carried (0 if none).
        name: a label for plots and reports.
    """

    lonlat_deg: FloatArray
    name: str = ""
    _meta: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        ring = np.asarray(self.lonlat_deg, dtype=np.float64)
        if ring.ndim != 2 or ring.shape[1] not in (2, 3):
            raise CoverageInputError(
                f"field boundary must be a list of (lon, lat[, alt]) points, got shape {ring.shape}"
            )
        if ring.shape[1] == 2:
            ring = np.column_stack([ring, np.zeros(len(ring))])
        if not np.all(np.isfinite(ring)):
            raise CoverageInputError("field boundary contains NaN or inf coordinates")
        if len(ring) and np.allclose(ring[0, :2], ring[-1, :2]):
            ring = ring[:-1]  # a closed ring (GeoJSON/KML style) repeats the first vertex
        keep = np.ones(len(ring), dtype=bool)
        if len(ring) > 1:
            keep[1:] = np.any(np.abs(np.diff(ring[:, :2], axis=0)) > 0.0, axis=1)
        ring = ring[keep]
        if len(ring) < 3:
            raise CoverageInputError(
                f"field boundary is empty or degenerate: {len(ring)} distinct vertices, need >= 3"
            )
        if np.any(np.abs(ring[:, 1]) > 90.0) or np.any(np.abs(ring[:, 0]) > 180.0):
            raise CoverageInputError(
                "field boundary has latitude outside [-90, 90] or longitude outside [-180, 180]; "
                "coordinates must be (lon, lat) in that order, as GeoJSON and KML store them"
            )
        poly = Polygon(ring[:, :2])
        if not poly.is_valid:
            raise CoverageInputError(
                f"field boundary is not a simple polygon ({explain_validity(poly)}); "
                "reorder the vertices so the boundary does not cross itself"
            )
        if poly.area <= 0.0:
            raise CoverageInputError("field boundary encloses no area; check the vertices")
        object.__setattr__(self, "lonlat_deg", ring)

    @classmethod
    def from_lonlat(cls, lonlat_deg: ArrayLike, name: str = "") -> "Field":
        """A field from (lon, lat[, alt]) vertices."""
        return cls(np.asarray(lonlat_deg, dtype=np.float64), name=name)

    @classmethod
    def from_geojson(cls, source: str | Path | dict[str, Any]) -> "Field":
        """A field from a GeoJSON file or object (Polygon, or a Feature/FeatureCollection of one)."""
        data = _read_json(source) if not isinstance(source, dict) else source
        geom = _first_polygon(data)
        rings = geom["coordinates"]
        if not rings:
            raise CoverageInputError("GeoJSON polygon has no rings; the field boundary is empty")
        if len(rings) > 1:
            raise CoverageInputError(
                "GeoJSON polygon has holes (interior rings), which the planner does not support; "
                "remove the interior rings or split the field"
            )
        name = ""
        if isinstance(data, dict) and data.get("type") == "Feature":
            name = str((data.get("properties") or {}).get("name", ""))
        return cls(np.asarray(rings[0], dtype=np.float64), name=name)

    @classmethod
    def from_kml(cls, source: str | Path) -> "Field":
        """A field from the first ``<coordinates>`` of a KML file (LineString or Polygon)."""
        try:
            root = ET.parse(str(source)).getroot()
        except (OSError, ET.ParseError) as exc:
            raise CoverageInputError(f"cannot read KML field file {source}: {exc}") from exc
        coords = [e for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "coordinates"]
        if not coords or not (coords[0].text or "").strip():
            raise CoverageInputError(f"KML file {source} has no <coordinates>; the field is empty")
        pts = []
        for tup in (coords[0].text or "").split():
            try:
                pts.append([float(v) for v in tup.split(",")][:3])
            except ValueError as exc:
                raise CoverageInputError(
                    f"KML coordinate {tup!r} is not 'lon,lat[,alt]'"
                ) from exc
        if any(len(p) < 2 for p in pts):
            raise CoverageInputError("KML coordinates must be 'lon,lat[,alt]' tuples")
        pts = [p + [0.0] * (3 - len(p)) for p in pts]
        names = [e for e in root.iter() if e.tag.rsplit("}", 1)[-1] == "name"]
        name = (names[0].text or "").strip() if names else ""
        return cls(np.asarray(pts, dtype=np.float64), name=name)

    @classmethod
    def load(cls, path: str | Path) -> "Field":
        """A field from a ``.geojson``/``.json`` or ``.kml`` file, chosen by suffix."""
        p = Path(path)
        suffix = p.suffix.lower()
        if suffix in (".geojson", ".json"):
            return cls.from_geojson(p)
        if suffix == ".kml":
            return cls.from_kml(p)
        raise CoverageInputError(
            f"field file {p} has unknown suffix {suffix!r}; use .geojson, .json or .kml"
        )

    @property
    def centroid_lat_lon_deg(self) -> tuple[float, float]:
        """(lat_deg, lon_deg) of the polygon centroid (planar in degrees; fine for a field)."""
        c = Polygon(self.lonlat_deg[:, :2]).centroid
        return (float(c.y), float(c.x))

    def polygon_en(self, ltp: LocalTangentPlane) -> Polygon:
        """The field as a shapely polygon in the tangent plane's (east, north) metres."""
        enu = ltp.to_enu(self.lonlat_deg[:, 1], self.lonlat_deg[:, 0], ltp.origin_alt_m)
        return Polygon(enu[:, :2])

    def to_geojson(self) -> dict[str, Any]:
        """The field as a GeoJSON Feature (closed ring)."""
        ring = np.vstack([self.lonlat_deg, self.lonlat_deg[:1]])
        return {
            "type": "Feature",
            "properties": {"name": self.name},
            "geometry": {"type": "Polygon", "coordinates": [ring[:, :2].tolist()]},
        }


def _read_json(source: str | Path) -> Any:
    try:
        with open(source, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, json.JSONDecodeError) as exc:
        raise CoverageInputError(f"cannot read GeoJSON field file {source}: {exc}") from exc


def _first_polygon(data: Any) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise CoverageInputError("GeoJSON must be an object (Polygon, Feature or FeatureCollection)")
    kind = data.get("type")
    if kind == "FeatureCollection":
        for feat in data.get("features") or []:
            geom = (feat or {}).get("geometry") or {}
            if geom.get("type") == "Polygon":
                return dict(geom)
        raise CoverageInputError("GeoJSON FeatureCollection holds no Polygon; the field is empty")
    if kind == "Feature":
        return _first_polygon(data.get("geometry") or {})
    if kind == "Polygon":
        return data
    raise CoverageInputError(
        f"GeoJSON geometry type {kind!r} is not a Polygon; give the field boundary as a Polygon"
    )


def load_sample_field(kind: str = "geojson") -> Field:
    """The packaged sample field next to the original SITL home (46.4529N, 11.4909E).

    Args:
        kind: ``"geojson"`` or ``"kml"``; both files hold the same boundary.
    """
    name = {"geojson": SAMPLE_FIELD_GEOJSON, "kml": SAMPLE_FIELD_KML}.get(kind)
    if name is None:
        raise CoverageInputError(f"kind must be 'geojson' or 'kml', got {kind!r}")
    ref = resources.files("bambi_fw.data").joinpath(name)
    with resources.as_file(ref) as p:
        return Field.load(p)


def sample_home_lat_lon_deg() -> tuple[float, float]:
    """The home position of the original's "Waldpeter" test field (SITL home), degrees."""
    return (46.452895, 11.490920)
