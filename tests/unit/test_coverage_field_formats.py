"""Field readers and writers against hand-written GeoJSON and KML documents.

Covers ``Field.from_geojson`` (and its walker ``_collect_geojson``: every nesting, names,
notes with their JSON paths, errors), ``Field.from_kml`` (Polygons with holes, MultiGeometry,
closed and open LineStrings, Points, namespaced and bare KML, coordinate parsing, errors that
name the file), ``Field.to_geojson`` (ring closure, Polygon vs MultiPolygon, 2-D positions),
``Field.swapped``, ``Parcel.polygon_deg``, ``Field.load`` and ``load_sample_field`` errors.
Expected values are the hand-written coordinates (lon, lat[, alt]) of each document.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from shapely import Polygon

from bambi_fw.coverage.errors import CoverageInputError
from bambi_fw.coverage.field import Field, Parcel, load_sample_field

# A 0.002 x 0.001 deg meadow with a 0.0004 x 0.0002 deg pond inside it (lon, lat).
OUTER = [[11.490, 46.450], [11.492, 46.450], [11.492, 46.451], [11.490, 46.451]]
POND = [[11.4908, 46.4504], [11.4912, 46.4504], [11.4912, 46.4506], [11.4908, 46.4506]]
# A second parcel east of the first, a triangle.
TRI = [[11.494, 46.450], [11.495, 46.450], [11.4945, 46.451]]


def closed(ring: list[list[float]]) -> list[list[float]]:
    return [*ring, ring[0]]


def poly(*rings: list[list[float]]) -> dict:
    return {"type": "Polygon", "coordinates": [closed(r) for r in rings]}


def feature(geom: dict | None, **props: object) -> dict:
    return {"type": "Feature", "properties": dict(props), "geometry": geom}


def fc(*feats: dict, **extra: object) -> dict:
    return {"type": "FeatureCollection", "features": list(feats), **extra}


def kml_text(body: str, ns: bool = True) -> str:
    head = '<kml xmlns="http://www.opengis.net/kml/2.2">' if ns else "<kml>"
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{head}<Document>{body}</Document></kml>'


def coords_text(ring: list[list[float]], alt: float | None = None) -> str:
    return " ".join(",".join(str(v) for v in ([*p, alt] if alt is not None else p)) for p in ring)


def kml_polygon(outer: list[list[float]], *holes: list[list[float]]) -> str:
    inner = "".join(
        f"<innerBoundaryIs><LinearRing><coordinates>{coords_text(closed(h))}</coordinates>"
        "</LinearRing></innerBoundaryIs>" for h in holes
    )
    return (f"<Polygon><outerBoundaryIs><LinearRing><coordinates>{coords_text(closed(outer))}"
            f"</coordinates></LinearRing></outerBoundaryIs>{inner}</Polygon>")


def placemark(inner: str, name: str | None = None) -> str:
    label = f"<name>{name}</name>" if name is not None else ""
    return f"<Placemark>{label}{inner}</Placemark>"


def write_kml(tmp_path: Path, body: str, ns: bool = True, fname: str = "f.kml") -> Path:
    p = tmp_path / fname
    p.write_text(kml_text(body, ns), encoding="utf-8")
    return p


def lonlat(parcel: Parcel) -> np.ndarray:
    return parcel.exterior_deg[:, :2]


# == GeoJSON reader ================================================================================
def test_feature_with_a_multipolygon_names_the_field_and_numbers_its_parts() -> None:
    gj = feature({"type": "MultiPolygon", "coordinates": [poly(OUTER)["coordinates"], poly(TRI)["coordinates"]]},
                 name="Wiese")
    f = Field.from_geojson(gj)
    assert f.name == "Wiese"  # the Feature's name, not the first part's "Wiese 1"
    assert [p.name for p in f.parcels] == ["Wiese 1", "Wiese 2"]
    np.testing.assert_array_equal(lonlat(f.parcels[0]), OUTER)
    np.testing.assert_array_equal(lonlat(f.parcels[1]), TRI)


def test_unnamed_multipolygon_parts_continue_the_parcel_numbering() -> None:
    tri_n = [[11.494, 46.452], [11.495, 46.452], [11.4945, 46.453]]
    gj = fc(feature(poly(OUTER), name="A"),
            feature({"type": "MultiPolygon", "coordinates": [poly(TRI)["coordinates"], poly(tri_n)["coordinates"]]}))
    f = Field.from_geojson(gj)
    assert [p.name for p in f.parcels] == ["A", "parcel 2", "parcel 3"]
    np.testing.assert_array_equal(lonlat(f.parcels[2]), tri_n)


@pytest.mark.parametrize("kind", ["Polygon", "MultiPolygon"])
@pytest.mark.parametrize("where", ["exterior", "hole"])
def test_non_number_geojson_coordinate_is_refused_naming_the_parcel(kind: str, where: str) -> None:
    outer, hole = closed(OUTER), closed(POND)
    if where == "exterior":
        outer = [outer[0], [outer[1][0], "46.45N"], *outer[2:]]
    else:
        hole = [hole[0], [hole[1][0], "46.45N"], *hole[2:]]
    rings = [outer, hole]
    geom = {"type": kind, "coordinates": rings if kind == "Polygon" else [rings]}
    with pytest.raises(CoverageInputError, match=r"Acker.*coordinates are not numbers"):
        Field.from_geojson(feature(geom, name="Acker"))


def test_non_number_vertex_given_to_from_lonlat_is_refused_naming_the_field() -> None:
    ring = [OUTER[0], [OUTER[1][0], "46.45N"], *OUTER[2:]]
    with pytest.raises(CoverageInputError, match=r"Acker.*coordinates are not numbers"):
        Field.from_lonlat(ring, name="Acker")


def test_named_feature_with_a_polygon_gives_its_name_to_the_parcel() -> None:
    f = Field.from_geojson(fc(feature(poly(OUTER, POND), name="Acker")))
    assert [p.name for p in f.parcels] == ["Acker"]
    assert f.name == "Acker"
    assert len(f.parcels[0].holes_deg) == 1
    np.testing.assert_array_equal(f.parcels[0].holes_deg[0][:, :2], POND)


@pytest.mark.parametrize("props", [{}, None, [1, 2]], ids=["no-name", "null", "not-an-object"])
def test_unnamed_features_get_numbered_parcel_names(props: object) -> None:
    a = {"type": "Feature", "properties": props, "geometry": poly(OUTER)}
    b = {"type": "Feature", "properties": props, "geometry": poly(TRI)}
    f = Field.from_geojson(fc(a, b))
    assert [p.name for p in f.parcels] == ["parcel 1", "parcel 2"]
    assert f.name == "parcel 1"


def test_unnamed_single_feature_is_named_after_its_first_parcel() -> None:
    f = Field.from_geojson(feature(poly(OUTER)))
    assert f.name == "parcel 1"


def test_feature_collection_properties_are_not_the_field_name() -> None:
    # "properties" on a FeatureCollection is a foreign member; only a top-level Feature names the field.
    f = Field.from_geojson(fc(feature(poly(OUTER), name="Nord"), properties={"name": "Hof"}))
    assert f.name == "Nord"


def test_name_is_inherited_through_any_nesting() -> None:
    inner_fc = fc(feature(poly(TRI)))
    gc = {"type": "GeometryCollection", "geometries": [poly(OUTER), {"type": "Point", "coordinates": [11.49, 46.45]}]}
    f = Field.from_geojson(fc(feature(gc, name="Ost"), feature(inner_fc, name="West")))
    assert [p.name for p in f.parcels] == ["Ost", "West"]
    assert f.notes == ("$.features[0].geometry.geometries[1]: Point ignored (not a field boundary)",)


def test_points_and_lines_are_listed_in_notes_with_their_path() -> None:
    gj = fc(
        feature({"type": "Point", "coordinates": [11.49, 46.45]}),
        feature(poly(OUTER), name="A"),
        feature({"type": "LineString", "coordinates": [[11.49, 46.45], [11.5, 46.46]]}),
        feature(None),
    )
    f = Field.from_geojson(gj)
    assert [p.name for p in f.parcels] == ["A"]
    assert f.notes == (
        "$.features[0].geometry: Point ignored (not a field boundary)",
        "$.features[2].geometry: LineString ignored (not a field boundary)",
        "$.features[3]: Feature without geometry ignored",
    )


def test_a_file_with_only_points_is_refused_listing_what_was_skipped() -> None:
    gj = fc(feature({"type": "MultiPoint", "coordinates": [[11.49, 46.45]]}))
    with pytest.raises(CoverageInputError) as exc:
        Field.from_geojson(gj)
    assert str(exc.value) == (
        "GeoJSON holds no Polygon or MultiPolygon; the field is empty "
        "($.features[0].geometry: MultiPoint ignored (not a field boundary))"
    )


def test_an_empty_feature_collection_is_refused_without_a_note_list() -> None:
    with pytest.raises(CoverageInputError) as exc:
        Field.from_geojson(fc())
    assert str(exc.value) == "GeoJSON holds no Polygon or MultiPolygon; the field is empty"


@pytest.mark.parametrize(
    "doc, message",
    [
        (fc(poly(OUTER), 3), r"^GeoJSON \$\.features\[1\] is not an object$"),
        ({"type": "FeatureCollection", "features": {"a": 1}}, r"^GeoJSON \$\.features must be a list$"),
        ({"type": "Polygon", "coordinates": []}, r"^GeoJSON \$: Polygon has no rings$"),
        ({"type": "MultiPolygon", "coordinates": [poly(OUTER)["coordinates"], []]},
         r"^GeoJSON \$: MultiPolygon part 1 has no rings$"),
        (fc(feature({"type": "Circle"})), r"^GeoJSON \$\.features\[0\]\.geometry: type 'Circle' is not a GeoJSON"),
    ],
    ids=["not-object", "features-not-list", "polygon-no-rings", "multipolygon-part", "unknown-type"],
)
def test_malformed_geojson_errors_name_the_json_path(doc: dict, message: str) -> None:
    with pytest.raises(CoverageInputError, match=message):
        Field.from_geojson(doc)


def test_geojson_file_that_is_not_an_object_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "list.geojson"
    p.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(CoverageInputError, match=r"^GeoJSON must be an object \(geometry, Feature or FeatureCollection\)$"):
        Field.from_geojson(p)


@pytest.mark.parametrize("content", [None, "{not json"], ids=["missing", "broken"])
def test_unreadable_geojson_file_names_the_file(tmp_path: Path, content: str | None) -> None:
    p = tmp_path / "field.geojson"
    if content is not None:
        p.write_text(content, encoding="utf-8")
    with pytest.raises(CoverageInputError, match="^cannot read GeoJSON field file " + re.escape(str(p)) + ": "):
        Field.from_geojson(p)


def test_geojson_file_is_read_as_utf8_whatever_the_locale(tmp_path: Path) -> None:
    # RFC 8259: JSON exchanged between systems is UTF-8. Read it under a plain ASCII C locale.
    p = tmp_path / "grün.geojson"
    p.write_bytes(json.dumps(feature(poly(OUTER), name="Grünfeld"), ensure_ascii=False).encode("utf-8"))
    code = ("import sys; from bambi_fw.coverage.field import Field; "
            "sys.stdout.buffer.write(Field.from_geojson(sys.argv[1]).name.encode('utf-8'))")
    env = dict(os.environ, LC_ALL="C", LANG="C", PYTHONUTF8="0", PYTHONCOERCECLOCALE="0")
    out = subprocess.run([sys.executable, "-c", code, str(p)], env=env, capture_output=True, timeout=60)
    assert out.returncode == 0, out.stderr.decode(errors="replace")
    assert out.stdout.decode("utf-8") == "Grünfeld"


# == GeoJSON writer ================================================================================
def test_one_parcel_is_written_as_a_closed_2d_polygon_with_its_hole() -> None:
    outer3 = [[*p, 612.5] for p in OUTER]  # an altitude is read but not written (2-D positions)
    f = Field.from_lonlat(outer3, name="Acker", holes=[POND])
    assert f.name == "Acker" and f.parcels[0].name == "Acker"
    gj = f.to_geojson()
    assert gj == {
        "type": "Feature",
        "properties": {"name": "Acker"},
        "geometry": {"type": "Polygon", "coordinates": [closed(OUTER), closed(POND)]},
    }


def test_two_parcels_are_written_as_a_multipolygon_and_read_back() -> None:
    src = fc(feature(poly(OUTER, POND), name="A"), feature(poly(TRI), name="B"))
    f = Field.from_geojson(src)
    gj = f.to_geojson()
    assert gj["geometry"] == {
        "type": "MultiPolygon",
        "coordinates": [[closed(OUTER), closed(POND)], [closed(TRI)]],
    }
    back = Field.from_geojson(json.loads(json.dumps(gj)))
    assert back.name == "A"
    assert len(back.parcels) == 2
    for a, b in zip(f.parcels, back.parcels):
        assert a.polygon_deg().equals(b.polygon_deg())


def test_polygon_deg_is_the_2d_ring_with_holes() -> None:
    f = Field.from_lonlat([[*p, 100.0] for p in OUTER], holes=[[[*p, 100.0] for p in POND]])
    pd = f.parcels[0].polygon_deg()
    expected = Polygon(OUTER, [POND])
    assert not pd.has_z
    assert pd.equals(expected)
    assert pd.area == pytest.approx(0.002 * 0.001 - 0.0004 * 0.0002, rel=1e-9)
    assert len(pd.interiors) == 1 and not pd.interiors[0].has_z


# == swapped =======================================================================================
def test_swapped_exchanges_lon_and_lat_and_keeps_holes_names_and_notes() -> None:
    f = Field(
        (Parcel(np.array([[*p, 5.0] for p in OUTER]), (np.array(POND),), "A"),),
        name="Hof",
        notes=("a note",),
    )
    s = f.swapped()
    assert s.name == "Hof"
    assert s.notes == ("a note",)
    assert s.parcels[0].name == "A"
    np.testing.assert_array_equal(s.parcels[0].exterior_deg[:, :2], [[p[1], p[0]] for p in OUTER])
    np.testing.assert_array_equal(s.parcels[0].exterior_deg[:, 2], 5.0)
    assert len(s.parcels[0].holes_deg) == 1
    np.testing.assert_array_equal(s.parcels[0].holes_deg[0][:, :2], [[p[1], p[0]] for p in POND])


def test_swapped_accepts_longitudes_up_to_90_degrees() -> None:
    ring = [[89.99, 10.0], [90.0, 10.0], [90.0, 10.01]]
    s = Field.from_lonlat(ring).swapped()
    np.testing.assert_array_equal(s.lonlat_deg[:, :2], [[10.0, 89.99], [10.0, 90.0], [10.01, 90.0]])


@pytest.mark.parametrize("lon0", [90.5, 120.0, -150.0])
def test_swapped_refuses_longitudes_that_cannot_be_latitudes(lon0: float) -> None:
    ring = [[lon0, 10.0], [lon0 + 0.01, 10.0], [lon0 + 0.01, 10.01]]
    f = Field.from_lonlat(ring)
    with pytest.raises(CoverageInputError, match=r"^longitude beyond \+-90 deg cannot be a swapped latitude$"):
        f.swapped()


# == KML reader ====================================================================================
@pytest.mark.parametrize("ns", [True, False], ids=["kml-namespace", "bare-tags"])
def test_kml_polygon_with_hole_and_unnamed_second_placemark(tmp_path: Path, ns: bool) -> None:
    body = placemark(kml_polygon(OUTER, POND), "Wiese") + placemark(kml_polygon(TRI))
    f = Field.from_kml(write_kml(tmp_path, body, ns))
    assert f.name == "Wiese"
    assert [p.name for p in f.parcels] == ["Wiese", "placemark 2"]
    np.testing.assert_array_equal(lonlat(f.parcels[0]), OUTER)
    np.testing.assert_array_equal(f.parcels[0].holes_deg[0][:, :2], POND)
    np.testing.assert_array_equal(lonlat(f.parcels[1]), TRI)
    assert f.notes == ()


def test_kml_coordinates_without_altitude_get_zero_and_mixed_tuples_are_fine(tmp_path: Path) -> None:
    # "lon,lat", "lon,lat,alt" and a stray fourth value may be mixed in one ring.
    text = "11.49,46.45 11.492,46.45,650 11.492,46.451,651,9 11.49,46.451 11.49,46.45"
    body = placemark(f"<Polygon><outerBoundaryIs><LinearRing><coordinates>{text}</coordinates>"
                     "</LinearRing></outerBoundaryIs></Polygon>", "m")
    f = Field.from_kml(write_kml(tmp_path, body))
    np.testing.assert_array_equal(f.lonlat_deg, [[11.49, 46.45, 0.0], [11.492, 46.45, 650.0],
                                                [11.492, 46.451, 651.0], [11.49, 46.451, 0.0]])
    assert f.lonlat_deg.dtype == np.float64


def test_kml_two_value_coordinates_have_zero_altitude(tmp_path: Path) -> None:
    body = placemark(kml_polygon(OUTER), "m")
    f = Field.from_kml(write_kml(tmp_path, body))
    np.testing.assert_array_equal(f.lonlat_deg, [[*p, 0.0] for p in OUTER])


def test_kml_multigeometry_polygon_with_a_point_has_no_point_note(tmp_path: Path) -> None:
    body = placemark("<MultiGeometry>" + kml_polygon(OUTER) + "<Point><coordinates>11.491,46.4505</coordinates>"
                     "</Point></MultiGeometry>", "Hof")
    f = Field.from_kml(write_kml(tmp_path, body))
    assert [p.name for p in f.parcels] == ["Hof"]
    assert f.notes == ()


@pytest.mark.parametrize("tag, ring", [("LineString", closed(OUTER)), ("LinearRing", closed(TRI))],
                         ids=["closed-linestring", "closed-triangle-ring"])
def test_kml_closed_line_is_a_boundary_and_noted(tmp_path: Path, tag: str, ring: list[list[float]]) -> None:
    body = placemark(f"<MultiGeometry><{tag}><coordinates>{coords_text(ring)}</coordinates></{tag}>"
                     "<Point><coordinates>11.491,46.4505</coordinates></Point></MultiGeometry>", "Rand")
    f = Field.from_kml(write_kml(tmp_path, body))
    assert [p.name for p in f.parcels] == ["Rand"]
    np.testing.assert_array_equal(lonlat(f.parcels[0]), ring[:-1])
    assert f.notes == (f"Rand: closed {tag} taken as a field boundary",)


def test_kml_open_line_is_ignored_with_a_note(tmp_path: Path) -> None:
    # four points, first != last: not a boundary
    line = [[11.49, 46.45], [11.492, 46.45], [11.492, 46.451], [11.49, 46.451]]
    body = (placemark(kml_polygon(TRI), "Feld")
            + placemark(f"<LineString><coordinates>{coords_text(line)}</coordinates></LineString>", "Weg"))
    f = Field.from_kml(write_kml(tmp_path, body))
    assert [p.name for p in f.parcels] == ["Feld"]
    assert f.notes == ("Weg: open LineString ignored (not a boundary)",)


def test_kml_point_placemark_is_noted(tmp_path: Path) -> None:
    body = (placemark("<Point><coordinates>11.491,46.4505</coordinates></Point>", "Hochsitz")
            + placemark(kml_polygon(TRI), "Feld"))
    f = Field.from_kml(write_kml(tmp_path, body))
    assert f.name == "Feld"
    assert f.notes == ("Hochsitz: Point ignored (not a boundary)",)


def test_kml_without_boundaries_lists_what_was_skipped(tmp_path: Path) -> None:
    p = write_kml(tmp_path, placemark("<Point><coordinates>11.491,46.4505</coordinates></Point>", "Hochsitz"))
    with pytest.raises(CoverageInputError) as exc:
        Field.from_kml(p)
    assert str(exc.value) == (
        f"KML file {p} has no Polygon or closed LineString placemark; the field is empty "
        "(Hochsitz: Point ignored (not a boundary))"
    )


def test_kml_placemark_without_geometry_says_no_geometry(tmp_path: Path) -> None:
    p = write_kml(tmp_path, placemark("", "leer"))
    with pytest.raises(CoverageInputError) as exc:
        Field.from_kml(p)
    assert str(exc.value).endswith("the field is empty (no geometry)")


def test_kml_without_placemark_is_refused(tmp_path: Path) -> None:
    p = write_kml(tmp_path, "<Folder/>")
    with pytest.raises(CoverageInputError, match="^KML file " + re.escape(str(p)) + " has no <Placemark>; the field is empty$"):
        Field.from_kml(p)


@pytest.mark.parametrize("content", [None, "<kml><Placemark>"], ids=["missing", "broken-xml"])
def test_unreadable_kml_names_the_file(tmp_path: Path, content: str | None) -> None:
    p = tmp_path / "x.kml"
    if content is not None:
        p.write_text(content, encoding="utf-8")
    with pytest.raises(CoverageInputError, match="^cannot read KML field file " + re.escape(str(p)) + ": "):
        Field.from_kml(p)


@pytest.mark.parametrize(
    "geometry",
    [
        "<Polygon><outerBoundaryIs><LinearRing><coordinates> </coordinates></LinearRing></outerBoundaryIs></Polygon>",
        "<Polygon><outerBoundaryIs><LinearRing></LinearRing></outerBoundaryIs></Polygon>",
        "<Polygon><outerBoundaryIs><LinearRing><coordinates>" + coords_text(closed(OUTER))
        + "</coordinates></LinearRing></outerBoundaryIs><innerBoundaryIs><LinearRing><coordinates>"
        "</coordinates></LinearRing></innerBoundaryIs></Polygon>",
        "<LineString><coordinates></coordinates></LineString>",
        "<LineString></LineString>",
    ],
    ids=["outer-empty", "outer-no-element", "inner-empty", "line-empty", "line-no-element"],
)
def test_kml_geometry_without_coordinates_names_the_file(tmp_path: Path, geometry: str) -> None:
    p = write_kml(tmp_path, placemark(geometry, "m"))
    with pytest.raises(CoverageInputError, match="^KML file " + re.escape(str(p)) + ": a geometry has no <coordinates>$"):
        Field.from_kml(p)


def test_kml_polygon_without_outer_boundary_names_the_placemark(tmp_path: Path) -> None:
    p = write_kml(tmp_path, placemark("<Polygon></Polygon>", "Teich"))
    with pytest.raises(CoverageInputError, match=r"^KML Teich: Polygon without <outerBoundaryIs>$"):
        Field.from_kml(p)


@pytest.mark.parametrize("tup", ["11.49;46.45", "11.49", "a,b"])
def test_kml_bad_coordinate_tuple_is_quoted(tmp_path: Path, tup: str) -> None:
    p = write_kml(tmp_path, placemark(f"<LineString><coordinates>{tup} 11.5,46.5</coordinates></LineString>", "m"))
    with pytest.raises(CoverageInputError, match="^KML coordinate " + re.escape(repr(tup)) + r" is not 'lon,lat\[,alt\]'$"):
        Field.from_kml(p)


# == load ==========================================================================================
def test_load_refuses_unknown_suffix_naming_it(tmp_path: Path) -> None:
    p = tmp_path / "field.shp"
    with pytest.raises(CoverageInputError, match=r"unknown suffix '\.shp'; use \.geojson, \.json or \.kml$"):
        Field.load(p)


def test_load_sample_field_refuses_unknown_kind() -> None:
    with pytest.raises(CoverageInputError, match=r"^kind must be 'geojson' or 'kml', got 'shp'$"):
        load_sample_field("shp")
