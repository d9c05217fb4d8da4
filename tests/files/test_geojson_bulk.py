"""A FeatureCollection's plain Polygons read column-wise (avoidd.files.geojson_bulk) are what the Feature-by-Feature
reader makes of them: the same zones in file order, the same obstacles, and the same first error in the file."""

from __future__ import annotations

import json
from typing import Any

import pytest

from avoidd.errors import InputError
from avoidd.files.worldfiles import parse_geojson, read_world_file, zone_obstacle
from avoidd.files.zone_formats import _feature, _Json
from avoidd.files.zones import Zone, ZoneList
from avoidd.frames import GeoOrigin

ORIGIN = GeoOrigin(47.3, 8.5)
D = 1e-4  # about 11 m of latitude


def square(lon: float, lat: float, closed: bool = True, alt: bool = False) -> list[list[Any]]:
    ring: list[list[Any]] = [[lon, lat], [lon + D, lat], [lon + D, lat + D], [lon, lat + D]]
    if closed:
        ring.append([lon, lat])
    return [p + [12.5] for p in ring] if alt else ring


def feature(geometry: dict[str, Any], **props: Any) -> dict[str, Any]:
    return {"type": "Feature", "properties": props or None, "geometry": geometry}


def poly(ring: list[list[Any]], **props: Any) -> dict[str, Any]:
    return feature({"type": "Polygon", "coordinates": [ring]}, **props)


MIXED = [
    poly(square(8.5010, 47.3010)),
    poly(square(8.5020, 47.3010, alt=True)),  # [lon, lat, altitude]
    feature({"type": "Point", "coordinates": [8.5030, 47.3010]}, radius_m=5.0),
    poly(square(8.5040, 47.3010), inclusion=False),
    {"type": "Feature", "properties": {}, "geometry": None},
    feature({"type": "LineString", "coordinates": [[8.5050, 47.3010], [8.5050, 47.3012]]}),
    poly([[8, 47], [8.001, 47], [8, 47.001], [8, 47]]),  # integers and floats
    feature({"type": "MultiPolygon", "coordinates": [[square(8.5060, 47.3010)], [square(8.5070, 47.3010)]]}),
    poly(square(8.5080, 47.3010, closed=False)[::-1]),  # clockwise, not closed
    poly(square(8.4, 47.2), inclusion=True),
    poly([[8.5090, 47.3010], [8.5090 + D / 2, 47.3010], [8.5090 + D, 47.3010], [8.5090, 47.3010 + D]]),  # straight
]


def one_by_one(features: list[Any], source: str = "f.geojson") -> list[Zone]:
    zones: list[Zone] = []
    for i, f in enumerate(features):
        _feature(_Json(source), f, f"features[{i}]", zones)
    return zones


def collection(features: list[Any]) -> dict[str, Any]:
    return {"type": "FeatureCollection", "features": features}


def test_mixed_collection_reads_as_feature_by_feature() -> None:
    w = parse_geojson(collection(MIXED), "f.geojson")
    assert isinstance(w.zones, ZoneList) and w.zones.block is not None and len(w.zones.block) == 6
    expected = one_by_one(MIXED)
    assert list(w.zones) == expected and w.zones == tuple(expected)
    assert w.zones[2:4] == tuple(expected[2:4]) and w.zones[-1] == expected[-1]
    obs = w.obstacles(ORIGIN)
    assert obs == tuple(zone_obstacle(z, ORIGIN) for z in expected)
    assert [name for name, _ in w.labelled(ORIGIN)] == [z.where for z in expected]


def test_a_file_of_many_plain_polygons(tmp_path: Any) -> None:
    feats = [poly(square(8.5 + 0.001 * (i % 50), 47.3 + 0.001 * (i // 50))) for i in range(500)]
    p = tmp_path / "zones.geojson"
    p.write_text(json.dumps(collection(feats)), encoding="utf-8")
    w = read_world_file(p)
    assert isinstance(w.zones, ZoneList) and w.zones.others == () and len(w.zones) == 500
    assert list(w.zones) == one_by_one(feats, str(p))
    assert w.obstacles(ORIGIN) == tuple(zone_obstacle(z, ORIGIN) for z in one_by_one(feats, str(p)))


BAD_RINGS = [
    ([[8.5, 47.3], [8.6, 47.3], [8.5, 47.3], [8.6, 47.3]], "needs at least 3 distinct positions, got 2"),
    ([[8.5, 47.3], [8.6, 95.0], [8.5, 47.4]], "latitude 95.0 is outside [-90, 90]"),
    ([[8.5, 47.3], [True, 47.3], [8.5, 47.4]], "must be a finite number, got a boolean"),
    ([[8.5, 47.3], ["8.6", 47.3], [8.5, 47.4]], "must be a finite number, got a string"),
    ([[8.5, 47.3], [8.6], [8.5, 47.4]], "must be a position [longitude, latitude]"),
    ([[8.5, 47.3], [10**400, 47.3], [8.5, 47.4]], "must be a finite number"),
    ([], "needs at least 3 distinct positions, got 0"),
]


@pytest.mark.parametrize(("ring", "problem"), BAD_RINGS)
def test_a_bad_ring_is_refused_as_before(ring: list[Any], problem: str) -> None:
    """The bad ring comes after plain ones and before a bad circle: the message names it, as one by one."""
    feats = [poly(square(8.5, 47.3)), poly(ring), feature({"type": "Point", "coordinates": [8.5, 47.3]})]
    with pytest.raises(InputError) as one:
        one_by_one(feats)
    with pytest.raises(InputError) as bulk:
        parse_geojson(collection(feats), "f.geojson")
    assert str(bulk.value) == str(one.value)
    assert "features[1].geometry.coordinates[0]" in str(bulk.value) and problem in str(bulk.value)


def test_the_first_bad_zone_in_the_file_is_named_when_the_obstacles_are_built() -> None:
    crossing = [[8.5, 47.3], [8.5 + D, 47.3 + D], [8.5 + D, 47.3], [8.5, 47.3 + D]]  # a bow tie
    line = feature(
        {"type": "LineString", "coordinates": [[8.5, 47.3], [8.5 + D, 47.3 + D], [8.5 + D, 47.3], [8.5, 47.3 + D]]}
    )
    for feats, bad in (([poly(square(8.5, 47.3)), poly(crossing), line], 1), ([line, poly(crossing)], 0)):
        w = parse_geojson(collection(feats), "f.geojson")
        with pytest.raises(InputError, match=rf"features\[{bad}\]\.geometry\.coordinates.*(self-intersecting|crosses)"):
            w.obstacles(ORIGIN)
