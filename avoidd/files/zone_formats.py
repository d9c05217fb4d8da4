"""GeoJSON (RFC 7946) and QGroundControl .plan documents, parsed into the geodetic zones of `avoidd.files.zones`.

Every error is one line naming the file and the JSON path (``zones.geojson: features[3].geometry.coordinates:
...``). GeoJSON orders coordinates [longitude, latitude]; a .plan orders them [latitude, longitude].
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from avoidd.errors import InputError, short_repr
from avoidd.files.geojson_bulk import plain_polygons
from avoidd.files.zones import GeoWorld, Zone, ZoneList
from avoidd.frames import GeoOrigin
from avoidd.guarantees import MAX_COORDINATE_M, plain_number


class _Json:
    """Typed access to a parsed JSON document with errors that name the file and the JSON path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> InputError:
        return InputError(f"{self.source}: {path}" if path else self.source, message)

    def get(self, obj: Any, key: str, path: str, kind: type | tuple[type, ...]) -> Any:
        if not isinstance(obj, Mapping) or key not in obj:
            raise self.fail(f"{path}.{key}" if path else key, "is required")
        v = obj[key]
        kinds = _tuple(kind)
        if not isinstance(v, kinds) or (isinstance(v, bool) and bool not in kinds):
            names = " or ".join(_TYPE_NAMES[t] for t in kinds)
            raise self.fail(f"{path}.{key}" if path else key, f"must be {names}, got {_json_name(v)}")
        return v

    def number(self, v: Any, path: str) -> float:
        f = plain_number(v)
        if f is None:
            raise self.fail(path, f"must be a finite number, got {_json_name(v)} {short_repr(v)}")
        return f

    def latlon(self, lat: Any, lon: Any, path: str) -> tuple[float, float]:
        la, lo = self.number(lat, path), self.number(lon, path)
        if not -90.0 <= la <= 90.0:
            raise self.fail(path, f"latitude {la} is outside [-90, 90]")
        if not -180.0 <= lo <= 180.0:
            raise self.fail(path, f"longitude {lo} is outside [-180, 180]")
        return (la, lo)

    def position(self, v: Any, path: str, lon_first: bool) -> tuple[float, float]:
        if not isinstance(v, list) or len(v) < 2:
            order = "[longitude, latitude]" if lon_first else "[latitude, longitude]"
            raise self.fail(path, f"must be a position {order}, got {short_repr(v)}")
        return self.latlon(v[1], v[0], path) if lon_first else self.latlon(v[0], v[1], path)

    def positions(self, v: Any, path: str, lon_first: bool, minimum: int) -> tuple[tuple[float, float], ...]:
        if not isinstance(v, list):
            raise self.fail(path, f"must be a list of positions, got {_json_name(v)}")
        pts = _fast_positions(v, lon_first)
        if pts is None:  # something is wrong (or unusual): the element-wise path finds it and names it
            pts = tuple(self.position(p, f"{path}[{i}]", lon_first) for i, p in enumerate(v))
        distinct = len(set(pts))
        if distinct < minimum:
            raise self.fail(path, f"needs at least {minimum} distinct positions, got {distinct}")
        return pts


def _fast_positions(v: list[Any], lon_first: bool) -> tuple[tuple[float, float], ...] | None:
    """(lat, lon) pairs of a list of plain, finite, in-range positions, checked in one pass; None for anything else.

    A plain loop (three times faster here than comprehensions): a world file may hold a million positions.
    """
    a, b = (1, 0) if lon_first else (0, 1)
    out = []
    for p in v:
        if type(p) is not list or len(p) < 2:
            return None
        la, lo = p[a], p[b]
        tla, tlo = type(la), type(lo)
        if (tla is not float and tla is not int) or (tlo is not float and tlo is not int):
            return None  # not a bool, not a string NumPy or float() would read
        if not (-90.0 <= la <= 90.0 and -180.0 <= lo <= 180.0):  # NaN fails too; a huge int before float() overflows
            return None
        out.append((la if tla is float else float(la), lo if tlo is float else float(lo)))
    return tuple(out) if out else None


_TYPE_NAMES = {
    dict: "an object",
    list: "an array",
    str: "a string",
    bool: "true or false",
    int: "a number",
    float: "a number",
}


def _tuple(kind: type | tuple[type, ...]) -> tuple[type, ...]:
    return kind if isinstance(kind, tuple) else (kind,)


def _json_name(v: Any) -> str:
    return {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null"}.get(
        type(v), "a number"
    )


def _geojson_geometry(j: _Json, g: Any, path: str, props: Mapping[str, Any], ppath: str, out: list[Zone]) -> None:
    """Zones of one geometry; `props` are its Feature's properties, found at `ppath`."""
    if not isinstance(g, Mapping):
        raise j.fail(path, f"must be a GeoJSON geometry object, got {_json_name(g)}")
    kind = j.get(g, "type", path, str)
    inclusion = props.get("inclusion", False)
    if not isinstance(inclusion, bool):
        raise j.fail(f"{ppath}.inclusion", f"must be true or false, got {inclusion!r}")
    if kind == "GeometryCollection":
        for i, sub in enumerate(j.get(g, "geometries", path, list)):
            _geojson_geometry(j, sub, f"{path}.geometries[{i}]" if path else f"geometries[{i}]", props, ppath, out)
        return
    cpath = f"{path}.coordinates" if path else "coordinates"
    coords = j.get(g, "coordinates", path, list)
    if kind == "Polygon":
        out.append(_geojson_polygon(j, coords, cpath, inclusion))
    elif kind == "MultiPolygon":
        for i, poly in enumerate(coords):
            out.append(_geojson_polygon(j, poly, f"{cpath}[{i}]", inclusion))
    elif kind == "LineString":
        if inclusion:
            raise j.fail(cpath, "a LineString is a wall and cannot be an inclusion zone")
        out.append(Zone("line", False, f"{j.source}: {cpath}", j.positions(coords, cpath, True, 2)))
    elif kind == "MultiLineString":
        for i, line in enumerate(coords):
            p = f"{cpath}[{i}]"
            out.append(Zone("line", False, f"{j.source}: {p}", j.positions(line, p, True, 2)))
    elif kind == "Point":
        radius = props.get("radius_m")
        if radius is None:
            raise j.fail(cpath, "a Point is a circle and needs a positive `radius_m` property")
        r = j.number(radius, f"{ppath}.radius_m")
        if not 0.0 < r <= MAX_COORDINATE_M:
            raise j.fail(f"{ppath}.radius_m", f"must be positive and at most {MAX_COORDINATE_M:g} m, got {r:g}")
        out.append(Zone("circle", inclusion, f"{j.source}: {cpath}", (j.position(coords, cpath, True),), r))
    else:
        raise j.fail(
            f"{path}.type" if path else "type",
            f"{kind!r} is not supported (Polygon, MultiPolygon, LineString, MultiLineString, Point, "
            "GeometryCollection)",
        )


def _geojson_polygon(j: _Json, rings: Any, path: str, inclusion: bool) -> Zone:
    if not isinstance(rings, list) or not rings:
        raise j.fail(path, "a Polygon needs at least its outer ring")
    # Holes (rings[1:]) are filled: the obstacle is then a superset of the zone.
    ring = j.positions(rings[0], f"{path}[0]", True, 3)
    return Zone("polygon", inclusion, f"{j.source}: {path}[0]", ring)


def parse_geojson(doc: Any, source: str) -> GeoWorld:
    """Zones from a parsed GeoJSON document (FeatureCollection, Feature or a bare geometry)."""
    j = _Json(source)
    if not isinstance(doc, Mapping):
        raise j.fail("", f"must be a GeoJSON object, got {_json_name(doc)}")
    kind = j.get(doc, "type", "", str)
    zones: list[Zone] = []
    if kind == "FeatureCollection":
        features = j.get(doc, "features", "", list)
        block, rest = plain_polygons(source, features)  # most of a big file: checked together, column-wise
        feature_of: list[int] = []  # the Feature each of the other zones comes from
        for i in rest:
            f = features[i]
            z = _plain_polygon(source, f, i)
            if z is not None:
                zones.append(z)
            else:
                _feature(j, f, f"features[{i}]", zones)
            feature_of.extend([i] * (len(zones) - len(feature_of)))
        if block is None:
            return GeoWorld(source, tuple(zones))
        # File order: the block's rings and the other zones merged by their Features' indices.
        merged = np.argsort(np.array(block.feature + tuple(feature_of), dtype=np.int64), kind="stable")
        m = len(block)
        order = np.where(merged < m, merged, m - 1 - merged).tolist()
        return GeoWorld(source, ZoneList(block, zones, order))
    elif kind == "Feature":
        _feature(j, doc, "", zones)
    else:
        _geojson_geometry(j, doc, "", {}, "properties", zones)
    return GeoWorld(source, tuple(zones))


def _plain_polygon(source: str, f: Any, i: int) -> Zone | None:
    """The zone of a plain exclusion Polygon Feature, as `_feature` makes it; None for anything else (or wrong)."""
    if type(f) is not dict:
        return None
    g, props = f.get("geometry"), f.get("properties")
    if type(g) is not dict or g.get("type") != "Polygon":
        return None
    if props is not None and (type(props) is not dict or props.get("inclusion", False) is not False):
        return None
    rings = g.get("coordinates")
    if type(rings) is not list or not rings or type(rings[0]) is not list:
        return None
    pts = _fast_positions(rings[0], True)
    if pts is None or len(set(pts)) < 3:
        return None
    return Zone("polygon", False, f"{source}: features[{i}].geometry.coordinates[0]", pts)


def _feature(j: _Json, f: Any, path: str, out: list[Zone]) -> None:
    if not isinstance(f, Mapping):
        raise j.fail(path, f"must be a GeoJSON Feature object, got {_json_name(f)}")
    props = f.get("properties") or {}
    if not isinstance(props, Mapping):
        raise j.fail(f"{path}.properties", f"must be an object or null, got {_json_name(props)}")
    g = f.get("geometry")
    if g is None:
        return  # RFC 7946: a Feature may have no geometry
    pre = f"{path}." if path else ""
    _geojson_geometry(j, g, f"{pre}geometry", props, f"{pre}properties", out)


def parse_plan(doc: Any, source: str) -> GeoWorld:
    """Zones from a parsed QGroundControl .plan: geoFence polygons and circles, inclusion or not."""
    j = _Json(source)
    if not isinstance(doc, Mapping):
        raise j.fail("", f"must be a JSON object, got {_json_name(doc)}")
    if doc.get("fileType") not in (None, "Plan"):
        raise j.fail("fileType", f'must be "Plan", got {doc.get("fileType")!r}')
    fence = j.get(doc, "geoFence", "", dict)
    zones: list[Zone] = []
    polygons = j.get(fence, "polygons", "geoFence", list) if "polygons" in fence else []
    circles = j.get(fence, "circles", "geoFence", list) if "circles" in fence else []
    for i, p in enumerate(polygons):
        path = f"geoFence.polygons[{i}]"
        inclusion = j.get(p, "inclusion", path, bool)
        ring = j.positions(j.get(p, "polygon", path, list), f"{path}.polygon", False, 3)
        zones.append(Zone("polygon", inclusion, f"{source}: {path}.polygon", ring))
    for i, c in enumerate(circles):
        path = f"geoFence.circles[{i}]"
        inclusion = j.get(c, "inclusion", path, bool)
        circle = j.get(c, "circle", path, dict)
        center = j.position(j.get(circle, "center", f"{path}.circle", list), f"{path}.circle.center", False)
        r = j.number(j.get(circle, "radius", f"{path}.circle", (int, float)), f"{path}.circle.radius")
        if not 0.0 < r <= MAX_COORDINATE_M:
            raise j.fail(f"{path}.circle.radius", f"must be positive and at most {MAX_COORDINATE_M:g} m, got {r:g}")
        zones.append(Zone("circle", inclusion, f"{source}: {path}.circle", (center,), r))
    home = None
    mission = doc.get("mission")
    if isinstance(mission, Mapping) and isinstance(mission.get("plannedHomePosition"), list):
        hp = mission["plannedHomePosition"]
        if len(hp) >= 2:
            la, lo = j.latlon(hp[0], hp[1], "mission.plannedHomePosition")
            home = GeoOrigin(la, lo)
    return GeoWorld(source, tuple(zones), home)
