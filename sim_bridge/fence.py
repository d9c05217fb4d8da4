"""The scenario's obstacles as a MAVLink fence: exclusion polygons and circles (mission_type FENCE).

Polygons go out vertex by vertex as MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
(param1 = the polygon's vertex count), closed splines as their polyline (within
SPLINE_ERROR_M of the curve), circles as MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
(param1 = radius). Walls (half planes) and open splines enclose no finite area
a fence can describe, and are not served.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from avoidd.frames import GeoOrigin

MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION = 5004


@dataclass(frozen=True, slots=True)
class FenceItem:
    """One MISSION_ITEM_INT of the fence: command, param1, and the point as lat/lon in 1e-7 degrees."""

    command: int
    param1: float
    lat_e7: int
    lon_e7: int


def fence_items(obstacles: Iterable[object], origin: GeoOrigin) -> tuple[FenceItem, ...]:
    """The fence of `obstacles` (avoidd.geometry.obstacles values) around `origin`."""

    def geo(x: float, y: float) -> tuple[int, int]:
        lat, lon, _ = origin.to_geodetic(x, y)
        return round(lat * 1e7), round(lon * 1e7)

    items: list[FenceItem] = []
    for o in obstacles:
        kind = getattr(o, "kind", "")
        if kind == "circle":
            items.append(FenceItem(MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, float(o.radius), *geo(*o.center)))  # type: ignore[attr-defined]
            continue
        if kind == "polygon":
            ring = list(o.points)  # type: ignore[attr-defined]
        elif kind == "spline" and o.closed:  # type: ignore[attr-defined]
            ring = list(o.polyline)  # type: ignore[attr-defined]
        else:
            continue
        if len(ring) > 1 and ring[0] == ring[-1]:
            ring.pop()
        items.extend(
            FenceItem(MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, float(len(ring)), *geo(x, y)) for x, y in ring
        )
    return tuple(items)
