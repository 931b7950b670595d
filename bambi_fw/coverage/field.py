"""Field boundaries in WGS84: parcels (polygons with holes) read from GeoJSON or KML.

A field is one or more parcels; each parcel is an outer ring and any number of holes (a pond,
a barn). Every polygon of the file is read: GeoJSON Polygon/MultiPolygon inside a geometry,
Feature, FeatureCollection or GeometryCollection; KML Polygons (outer and inner boundaries) of
every Placemark, MultiGeometry included, and closed LineStrings (the original's border files).
Points and open lines are not boundaries: they are skipped and listed in ``Field.notes``, never
dropped silently. Coordinates are (lon, lat[, alt]) as both formats store them.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely import MultiPolygon, Polygon
from shapely.validation import explain_validity

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.geo import LocalTangentPlane

FloatArray = NDArray[np.float64]

SAMPLE_FIELD_GEOJSON = "sample_field.geojson"
SAMPLE_FIELD_KML = "sample-border-1.kml"


def _clean_ring(ring_in: ArrayLike, what: str) -> FloatArray:
    """(N, 3) (lon, lat, alt) ring, not closed, without repeated vertices; checked."""
    try:
        ring = np.asarray(ring_in, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise CoverageInputError(f"{what}: coordinates are not numbers ({exc})") from exc
    if ring.ndim != 2 or ring.shape[1] < 2:
        raise CoverageInputError(
            f"{what} must be a list of (lon, lat[, alt]) points, got shape {ring.shape}"
        )
    ring = ring[:, :3]
    if ring.shape[1] == 2:
        ring = np.column_stack([ring, np.zeros(len(ring))])
    if not np.all(np.isfinite(ring)):
        raise CoverageInputError(f"{what} contains NaN or inf coordinates")
    if len(ring) and np.array_equal(ring[0, :2], ring[-1, :2]):
        ring = ring[:-1]  # a closed ring (GeoJSON/KML style) repeats the first vertex
    keep = np.ones(len(ring), dtype=bool)
    if len(ring) > 1:
        keep[1:] = np.any(np.abs(np.diff(ring[:, :2], axis=0)) > 0.0, axis=1)
    ring = ring[keep]
    if len(ring) < 3:
        raise CoverageInputError(
            f"{what} is empty or degenerate: {len(ring)} distinct vertices, need >= 3"
        )
    if np.any(np.abs(ring[:, 1]) > 90.0) or np.any(np.abs(ring[:, 0]) > 180.0):
        raise CoverageInputError(
            f"{what} has latitude outside [-90, 90] or longitude outside [-180, 180]; "
            "coordinates must be (lon, lat) in that order, as GeoJSON and KML store them"
        )
    return ring


@dataclass(frozen=True)
class Parcel:
    """One polygon of a field, WGS84.

    Attributes:
        exterior_deg: (N, 3) outer ring (lon_deg, lat_deg, alt_m), not closed.
        holes_deg: inner rings (ponds, buildings), each (M, 3), not closed; never surveyed.
        name: label from the file (Feature ``properties.name``, Placemark ``<name>``).
    """

    exterior_deg: FloatArray
    holes_deg: tuple[FloatArray, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        label = f"parcel {self.name!r}" if self.name else "field boundary"
        ext = _clean_ring(self.exterior_deg, label)
        holes = tuple(_clean_ring(h, f"{label} hole {k + 1}") for k, h in enumerate(self.holes_deg))
        poly = Polygon(ext[:, :2], [h[:, :2] for h in holes])
        if not poly.is_valid:
            raise CoverageInputError(
                f"{label} is not a simple polygon ({explain_validity(poly)}); reorder the "
                "vertices so the boundary does not cross itself and holes lie inside it"
            )
        if poly.area <= 0.0:
            raise CoverageInputError(f"{label} encloses no area; check the vertices")
        object.__setattr__(self, "exterior_deg", ext)
        object.__setattr__(self, "holes_deg", holes)

    def polygon_deg(self) -> Polygon:
        """The parcel as a shapely polygon in (lon, lat) degrees."""
        return Polygon(self.exterior_deg[:, :2], [h[:, :2] for h in self.holes_deg])

    def polygon_en(self, ltp: LocalTangentPlane) -> Polygon:
        """The parcel in the tangent plane's (east, north) metres."""

        def en(r: FloatArray) -> FloatArray:
            return ltp.to_enu(r[:, 1], r[:, 0], ltp.origin_alt_m)[:, :2]

        return Polygon(en(self.exterior_deg), [en(h) for h in self.holes_deg])


@dataclass(frozen=True)
class Field:
    """A field: one or more parcels in WGS84.

    Attributes:
        parcels: the parcels; overlapping parcels are allowed (their union is surveyed).
        name: a label for plots and reports.
        notes: what the reader skipped or assumed (Points ignored, lines taken as rings, ...).
    """

    parcels: tuple[Parcel, ...]
    name: str = ""
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        parcels = tuple(self.parcels)
        if not parcels:
            raise CoverageInputError(
                "the field has no polygon; give at least one Polygon/MultiPolygon (GeoJSON) or "
                "Placemark Polygon (KML)"
            )
        object.__setattr__(self, "parcels", parcels)
        object.__setattr__(self, "notes", tuple(self.notes))

    # -- construction ----------------------------------------------------------------------------
    @classmethod
    def from_lonlat(
        cls, lonlat_deg: ArrayLike, name: str = "", holes: Iterable[ArrayLike] = ()
    ) -> "Field":
        """A one-parcel field from (lon, lat[, alt]) vertices and optional holes."""
        # Parcel converts and checks the rings (a non-number vertex is refused by name there)
        return cls((Parcel(lonlat_deg, tuple(holes), name),), name=name)

    @classmethod
    def from_geojson(cls, source: str | Path | dict[str, Any]) -> "Field":
        """Every Polygon/MultiPolygon of a GeoJSON file or object (any nesting)."""
        data = _read_json(source) if not isinstance(source, dict) else source
        if not isinstance(data, dict):
            raise CoverageInputError("GeoJSON must be an object (geometry, Feature or FeatureCollection)")
        parcels: list[Parcel] = []
        notes: list[str] = []
        _collect_geojson(data, "", parcels, notes, path="$")
        name = str((data.get("properties") or {}).get("name", "")) if data.get("type") == "Feature" else ""
        if not parcels:
            raise CoverageInputError(
                "GeoJSON holds no Polygon or MultiPolygon; the field is empty"
                + (f" ({'; '.join(notes)})" if notes else "")
            )
        return cls(tuple(parcels), name=name or parcels[0].name, notes=tuple(notes))

    @classmethod
    def from_kml(cls, source: str | Path) -> "Field":
        """Every Placemark polygon of a KML file (outer + inner boundaries); Points are skipped."""
        try:
            root = ET.parse(str(source)).getroot()
        except (OSError, ET.ParseError) as exc:
            raise CoverageInputError(f"cannot read KML field file {source}: {exc}") from exc
        parcels: list[Parcel] = []
        notes: list[str] = []
        placemarks = [e for e in root.iter() if _tag(e) == "Placemark"]
        if not placemarks:
            raise CoverageInputError(f"KML file {source} has no <Placemark>; the field is empty")
        for k, pm in enumerate(placemarks):
            label = _kml_name(pm) or f"placemark {k + 1}"
            found = False
            for poly in (e for e in pm.iter() if _tag(e) == "Polygon"):
                outer = _kml_rings(poly, "outerBoundaryIs", source)
                inner = _kml_rings(poly, "innerBoundaryIs", source)
                if not outer:
                    raise CoverageInputError(f"KML {label}: Polygon without <outerBoundaryIs>")
                parcels.append(Parcel(outer[0], tuple(inner), label))
                found = True
            in_polygon = {id(c) for p in pm.iter() if _tag(p) == "Polygon" for c in p.iter()}
            for line in (e for e in pm.iter() if _tag(e) in ("LineString", "LinearRing") and id(e) not in in_polygon):
                pts = _kml_coords(line, source)
                if len(pts) >= 4 and np.allclose(pts[0, :2], pts[-1, :2]):
                    parcels.append(Parcel(pts, (), label))
                    notes.append(f"{label}: closed {_tag(line)} taken as a field boundary")
                    found = True
                else:
                    notes.append(f"{label}: open {_tag(line)} ignored (not a boundary)")
            if not found and any(_tag(e) == "Point" for e in pm.iter()):
                notes.append(f"{label}: Point ignored (not a boundary)")
        if not parcels:
            raise CoverageInputError(
                f"KML file {source} has no Polygon or closed LineString placemark; the field is "
                f"empty ({'; '.join(notes) or 'no geometry'})"
            )
        return cls(tuple(parcels), name=parcels[0].name, notes=tuple(notes))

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

    # -- views -----------------------------------------------------------------------------------
    @property
    def lonlat_deg(self) -> FloatArray:
        """Outer ring of the first parcel, (N, 3) (lon, lat, alt); kept for one-parcel callers."""
        return self.parcels[0].exterior_deg

    @property
    def centroid_lat_lon_deg(self) -> tuple[float, float]:
        """(lat_deg, lon_deg) of the parcels' centroid (planar in degrees; fine for a field)."""
        c = shapely.union_all([p.polygon_deg() for p in self.parcels]).centroid
        return (float(c.y), float(c.x))

    def swapped(self) -> "Field":
        """The same field with longitude and latitude exchanged (for a swapped-order check)."""
        def sw(r: FloatArray) -> FloatArray:
            return r[:, [1, 0, 2]]

        out = []
        for p in self.parcels:
            if np.any(np.abs(p.exterior_deg[:, 0]) > 90.0):
                raise CoverageInputError("longitude beyond +-90 deg cannot be a swapped latitude")
            out.append(Parcel(sw(p.exterior_deg), tuple(sw(h) for h in p.holes_deg), p.name))
        return Field(tuple(out), self.name, self.notes)

    def parcel_polygons_en(self, ltp: LocalTangentPlane) -> list[Polygon]:
        """Each parcel in the tangent plane's (east, north) metres."""
        return [p.polygon_en(ltp) for p in self.parcels]

    def polygon_en(self, ltp: LocalTangentPlane) -> Polygon | MultiPolygon:
        """The union of the parcels (holes removed) in the tangent plane's (east, north) metres."""
        return shapely.union_all(self.parcel_polygons_en(ltp))

    def to_geojson(self) -> dict[str, Any]:
        """The field as a GeoJSON Feature (Polygon for one parcel, else MultiPolygon)."""
        def ring(r: FloatArray) -> list[list[float]]:
            return np.vstack([r[:, :2], r[:1, :2]]).tolist()

        polys = [[ring(p.exterior_deg), *[ring(h) for h in p.holes_deg]] for p in self.parcels]
        geom = (
            {"type": "Polygon", "coordinates": polys[0]}
            if len(polys) == 1
            else {"type": "MultiPolygon", "coordinates": polys}
        )
        return {"type": "Feature", "properties": {"name": self.name}, "geometry": geom}


def _tag(e: ET.Element) -> str:
    return e.tag.rsplit("}", 1)[-1]


def _kml_name(pm: ET.Element) -> str:
    for c in pm:
        if _tag(c) == "name":
            return (c.text or "").strip()
    return ""


def _kml_coords(elem: ET.Element, source: str | Path) -> FloatArray:
    coords = next((e for e in elem.iter() if _tag(e) == "coordinates"), None)
    if coords is None or not (coords.text or "").strip():
        raise CoverageInputError(f"KML file {source}: a geometry has no <coordinates>")
    pts = []
    for tup in (coords.text or "").split():
        try:
            vals = [float(v) for v in tup.split(",")][:3]
        except ValueError as exc:
            raise CoverageInputError(f"KML coordinate {tup!r} is not 'lon,lat[,alt]'") from exc
        if len(vals) < 2:
            raise CoverageInputError(f"KML coordinate {tup!r} is not 'lon,lat[,alt]'")
        pts.append(vals + [0.0] * (3 - len(vals)))
    return np.asarray(pts, dtype=np.float64)


def _kml_rings(poly: ET.Element, which: str, source: str | Path) -> list[FloatArray]:
    return [_kml_coords(b, source) for b in poly if _tag(b) == which]


def _read_json(source: str | Path) -> Any:
    try:
        with open(source, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, json.JSONDecodeError) as exc:
        raise CoverageInputError(f"cannot read GeoJSON field file {source}: {exc}") from exc


def _collect_geojson(obj: Any, name: str, parcels: list[Parcel], notes: list[str], path: str) -> None:
    if not isinstance(obj, dict):
        raise CoverageInputError(f"GeoJSON {path} is not an object")
    kind = obj.get("type")
    if kind == "FeatureCollection":
        feats = obj.get("features")
        if not isinstance(feats, list):
            raise CoverageInputError(f"GeoJSON {path}.features must be a list")
        for k, feat in enumerate(feats):
            _collect_geojson(feat, name, parcels, notes, f"{path}.features[{k}]")
    elif kind == "Feature":
        props = obj.get("properties") or {}
        label = str(props.get("name", "")) if isinstance(props, dict) else ""
        geom = obj.get("geometry")
        if geom is None:
            notes.append(f"{path}: Feature without geometry ignored")
            return
        _collect_geojson(geom, label or name, parcels, notes, f"{path}.geometry")
    elif kind == "GeometryCollection":
        for k, g in enumerate(obj.get("geometries") or []):
            _collect_geojson(g, name, parcels, notes, f"{path}.geometries[{k}]")
    elif kind == "Polygon":
        rings = obj.get("coordinates") or []
        if not rings:
            raise CoverageInputError(f"GeoJSON {path}: Polygon has no rings")
        # the rings as read: Parcel converts and checks them, naming the parcel
        parcels.append(Parcel(rings[0], tuple(rings[1:]), name or f"parcel {len(parcels) + 1}"))
    elif kind == "MultiPolygon":
        for k, rings in enumerate(obj.get("coordinates") or []):
            if not rings:
                raise CoverageInputError(f"GeoJSON {path}: MultiPolygon part {k} has no rings")
            label = f"{name} {k + 1}" if name else f"parcel {len(parcels) + 1}"
            parcels.append(Parcel(rings[0], tuple(rings[1:]), label))
    elif kind in ("Point", "MultiPoint", "LineString", "MultiLineString"):
        notes.append(f"{path}: {kind} ignored (not a field boundary)")
    else:
        raise CoverageInputError(
            f"GeoJSON {path}: type {kind!r} is not a GeoJSON geometry, Feature or FeatureCollection"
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
