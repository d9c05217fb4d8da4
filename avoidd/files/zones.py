"""World files: no-fly zones in latitude and longitude (GeoJSON, QGroundControl .plan) as obstacles.

Reading and converting are two steps: `read_world_file` parses and checks a
file into geodetic zones (every error one line, naming the file and the JSON
path, e.g. ``zones.geojson: features[3].geometry.coordinates: ...``), and
`GeoWorld.obstacles(origin)` maps them to the core's local frame through
`avoidd.frames.GeoOrigin` (the replay learns its origin from the flight
after it has read the world).

What each zone becomes, and why it is sound (every obstacle contains the
zone it stands for, so a flight that avoids the obstacle avoids the zone):

* an exclusion polygon: a `Polygon` of its outer ring. Holes are filled
  (the obstacle is then a superset of the zone; the supervisor's classes
  have no holes);
* an exclusion circle: a `Circle`;
* a GeoJSON LineString (a wall of zero width): a `Polygon` of the line
  grown by `LINE_HALF_WIDTH_M` on each side, flat-capped. A zero-width
  obstacle has no interior for the supervisor's polygon tests, so it gets a
  thin one; a self-crossing line is refused (growing it would enclose land);
* an inclusion zone ("stay inside"): the obstacle is its outside, drawn as
  one simple `Polygon`, the *frame*: a box `INCLUSION_MARGIN_M` larger than
  the zone on every side, less the zone, less a slit `SLIT_M` wide from the
  zone's easternmost vertex out to the box's east side (a polygon with a
  hole is not simple; the slit makes it one). Every point of the slit lies
  within SLIT_M / 2 of the frame, and the supervisor keeps the vehicle more
  than its tolerance eps (always far more than 5 mm) from every obstacle,
  so the slit can never be flown through. It is one obstacle, not a ring of
  pieces, so theorem 3's separation (obstacles >= 2 (r_c + eps) apart)
  holds between it and the exclusion zones inside it, as it must. An
  inclusion circle is first replaced by its inscribed regular polygon of
  `CIRCLE_SIDES` sides (inside the disc, so its outside contains the disc's).
  The far side of the box is open: a vehicle that starts inside the zone
  never reaches it;

GeoJSON (RFC 7946) orders coordinates [longitude, latitude]; a Feature may
set the property ``inclusion: true`` (a Polygon, MultiPolygon or circle that
must be stayed inside; avoidd's extension, default false), and a Point is a
circle with the property ``radius_m``. A .plan file orders them [latitude,
longitude], as QGroundControl writes them, under ``geoFence.polygons`` and
``geoFence.circles``; its ``mission.plannedHomePosition`` is offered as an
origin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
import shapely
from shapely.geometry import LineString, box
from shapely.geometry import Polygon as ShapelyPolygon

from avoidd.errors import GeometryError, InputError
from avoidd.frames import GeoOrigin
from avoidd.geometry.bulk import IntArray, polygons_from_arrays
from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import Circle, Obstacle, Polygon

LINE_HALF_WIDTH_M = 0.05
SLIT_M = 0.01
INCLUSION_MARGIN_M = 1000.0
CIRCLE_SIDES = 72


@dataclass(frozen=True)
class Zone:
    """One geodetic zone: a ring of (lat, lon), a circle, or a line; `where` names its place in the file."""

    kind: str  # "polygon", "circle" or "line"
    inclusion: bool
    where: str
    points: tuple[tuple[float, float], ...] = ()  # (lat, lon); the centre for a circle
    radius_m: float = 0.0


@dataclass(frozen=True, eq=False)
class PolygonBlock:
    """Plain exclusion polygons of a GeoJSON FeatureCollection, column-wise (a file may hold 200,000 of them).

    Ring k is ``latlon[starts[k]:starts[k + 1]]``, rows of (lat, lon) as the file gives them (its closing
    position included), read from ``features[feature[k]]``; `avoidd.files.geojson_bulk` checked each as
    `Zone` requires. Its zones are made only when asked for (`zone`); its obstacles all at once.
    """

    source: str
    latlon: FloatArray
    starts: IntArray
    feature: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.feature)

    def where(self, k: int) -> str:
        return f"{self.source}: features[{self.feature[k]}].geometry.coordinates[0]"

    def zone(self, k: int) -> Zone:
        s, e = int(self.starts[k]), int(self.starts[k + 1])
        pts = tuple(zip(self.latlon[s:e, 0].tolist(), self.latlon[s:e, 1].tolist(), strict=True))
        return Zone("polygon", False, self.where(k), pts)

    def local(self, origin: GeoOrigin) -> tuple[FloatArray, FloatArray]:
        """Every ring's points in the local frame around `origin` (x east, y north), in one vectorised call."""
        return origin.to_local_many(self.latlon[:, 0], self.latlon[:, 1])

    def polygons(self, xs: FloatArray, ys: FloatArray) -> list[Polygon | None]:
        """Each ring's Polygon from its local points, None where the bulk checks decline it (see `obstacle`)."""
        return polygons_from_arrays(np.column_stack([xs, ys]), self.starts)

    def obstacle(self, k: int, origin: GeoOrigin, xs: FloatArray, ys: FloatArray) -> Obstacle:
        """Ring k built alone, the ordinary way: accepted as `Polygon` accepts it, or refused naming the zone."""
        s, e = int(self.starts[k]), int(self.starts[k + 1])
        return zone_obstacle(self.zone(k), origin, list(zip(xs[s:e].tolist(), ys[s:e].tolist(), strict=True)))


class ZoneList(Sequence[Zone]):
    """A file's zones in file order: a `PolygonBlock`'s and the others', a `Zone` made when one is asked for.

    `order[i]` is k >= 0 for the block's ring k, -1 - j for ``others[j]``.
    """

    def __init__(self, block: PolygonBlock | None, others: Sequence[Zone], order: Sequence[int] | None = None) -> None:
        self.block = block
        self.others = tuple(others)
        self.order = tuple(range(-1, -1 - len(self.others), -1)) if order is None else tuple(order)

    def __len__(self) -> int:
        return len(self.order)

    @overload
    def __getitem__(self, i: int) -> Zone: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[Zone, ...]: ...
    def __getitem__(self, i: int | slice) -> Zone | tuple[Zone, ...]:
        if isinstance(i, slice):
            return tuple(self[k] for k in range(*i.indices(len(self))))
        k = self.order[i]
        return self.others[-1 - k] if k < 0 or self.block is None else self.block.zone(k)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sequence) and tuple(self) == tuple(other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return f"ZoneList({len(self)} zones, {0 if self.block is None else len(self.block)} in a block)"

    def wheres(self) -> list[str]:
        """Each zone's `where`, without making the block's zones."""
        b, o = self.block, self.others
        return [o[-1 - k].where if k < 0 or b is None else b.where(k) for k in self.order]

    def obstacles(self, origin: GeoOrigin) -> list[Obstacle]:
        """The zones as obstacles, in file order; the first bad zone in the file is refused (InputError naming it)."""
        b = self.block
        xs, ys = (np.zeros(0), np.zeros(0)) if b is None else b.local(origin)
        block = [] if b is None else b.polygons(xs, ys)
        others = self.others
        rings = _local_rings(others, origin)
        plain = [j for j, z in enumerate(others) if z.kind == "polygon" and not z.inclusion]
        built: list[Obstacle | None] = [None] * len(others)
        for j, p in zip(plain, polygons_from_arrays(*_flat([rings[j] for j in plain])), strict=True):
            built[j] = p
        out: list[Obstacle] = []
        for k in self.order:  # what the bulk checks declined is built alone, in file order
            o = block[k] if k >= 0 else built[-1 - k]
            if o is None:
                o = (
                    b.obstacle(k, origin, xs, ys)
                    if k >= 0 and b is not None
                    else zone_obstacle(others[-1 - k], origin, rings[-1 - k])
                )
            out.append(o)
        return out


@dataclass(frozen=True)
class GeoWorld:
    """The zones of one file, and the origin the file suggests (a .plan's planned home), if any."""

    source: str
    zones: Sequence[Zone]  # a ZoneList (a GeoJSON FeatureCollection's) or a tuple
    suggested_origin: GeoOrigin | None = None

    def _list(self) -> ZoneList:
        return self.zones if isinstance(self.zones, ZoneList) else ZoneList(None, self.zones)

    def obstacles(self, origin: GeoOrigin) -> tuple[Obstacle, ...]:
        """The zones as obstacles in the local frame around `origin`, in file order."""
        return tuple(self._list().obstacles(origin))

    def labelled(self, origin: GeoOrigin) -> tuple[tuple[str, Obstacle], ...]:
        """(`file: path`, obstacle) pairs, to name an obstacle in a message."""
        zl = self._list()
        return tuple(zip(zl.wheres(), zl.obstacles(origin), strict=True))


def _flat(rings: Sequence[Sequence[tuple[float, float]]]) -> tuple[FloatArray, IntArray]:
    xy = np.array([c for r in rings for p in r for c in p], dtype=np.float64).reshape(-1, 2)
    return xy, np.concatenate(([0], np.cumsum([len(r) for r in rings]))).astype(np.int64)


def _local_ring(z: Zone, origin: GeoOrigin) -> list[tuple[float, float]]:
    return [origin.to_local(lat, lon) for lat, lon in z.points]


def _local_rings(zones: Sequence[Zone], origin: GeoOrigin) -> list[list[tuple[float, float]]]:
    """Every zone's points in the local frame, converted in one vectorised call."""
    if not zones:
        return []
    ll = np.array([c for z in zones for p in z.points for c in p], dtype=np.float64).reshape(-1, 2)
    xs, ys = origin.to_local_many(ll[:, 0], ll[:, 1])
    flat = list(zip(xs.tolist(), ys.tolist(), strict=True))
    out = []
    k = 0
    for z in zones:
        out.append(flat[k : k + len(z.points)])
        k += len(z.points)
    return out


def zone_obstacle(z: Zone, origin: GeoOrigin, local: Sequence[tuple[float, float]] | None = None) -> Obstacle:
    """The obstacle a zone stands for (see the module docstring for why each is sound).

    `local`: the zone's points already in the local frame.
    """
    try:
        if z.kind == "circle":
            c = local[0] if local is not None else origin.to_local(*z.points[0])
            if not z.inclusion:
                return Circle(c, z.radius_m)
            k = z.radius_m
            angles = [2.0 * math.pi * i / CIRCLE_SIDES for i in range(CIRCLE_SIDES)]
            ring = [(c[0] + k * math.cos(a), c[1] + k * math.sin(a)) for a in angles]
            return inclusion_frame(ring)
        if z.kind == "line":
            pts = list(local) if local is not None else _local_ring(z, origin)
            line = LineString(pts)
            if not line.is_simple:
                raise GeometryError("the line crosses itself")
            grown = line.buffer(LINE_HALF_WIDTH_M, cap_style="square", join_style="mitre", mitre_limit=2.0)
            return Polygon(tuple(grown.exterior.coords))
        ring = list(local) if local is not None else _local_ring(z, origin)
        return inclusion_frame(ring) if z.inclusion else Polygon(tuple(ring))
    except GeometryError as e:
        raise InputError(z.where, str(e)) from None


def inclusion_frame(ring: Sequence[tuple[float, float]], margin_m: float = INCLUSION_MARGIN_M) -> Polygon:
    """The outside of a simple zone, out to a box `margin_m` beyond it, as one simple slit Polygon."""
    zone = Polygon(tuple(ring))  # validates: simple, >= 3 vertices
    inner = ShapelyPolygon(zone.points)
    x0, y0, x1, y1 = inner.bounds
    m = margin_m + max(x1 - x0, y1 - y0)
    px, py = max(zone.points, key=lambda p: (p[0], p[1]))
    slit = box(px - SLIT_M, py - SLIT_M / 2.0, x1 + m + 1.0, py + SLIT_M / 2.0)
    frame = box(x0 - m, y0 - m, x1 + m, y1 + m).difference(shapely.union(inner, slit))
    if not isinstance(frame, ShapelyPolygon) or len(frame.interiors) != 0:
        raise GeometryError("cannot draw the outside of this inclusion zone as one simple polygon")
    return Polygon(tuple(frame.exterior.coords))
