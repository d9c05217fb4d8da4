"""The plain Polygon Features of a GeoJSON FeatureCollection, read and checked together, column-wise.

A file of building footprints is 200,000 Features, each a Polygon of a handful of
positions and nothing else. `plain_polygons` picks those out in one loop over the
Features (their types only), then checks all their outer rings' positions at once:
every position a list whose first two values are numbers (not booleans, not
strings), latitude in [-90, 90] and longitude in [-180, 180], and each ring with at
least 3 distinct positions: exactly what `avoidd.files.zone_formats` checks of one
ring (`_Json.positions`). The rings that pass become one `PolygonBlock`; every other
Feature (an inclusion zone, a circle, a line, a MultiPolygon, and any ring that fails
a check here) is returned by index, for the Feature-by-Feature reader, which reads it
or refuses it with its one-line message. A file whose positions are not all lists of
numbers at all goes to that reader whole.

>>> square = {"type": "Polygon", "coordinates": [[[8.5, 47.3], [8.6, 47.3], [8.5, 47.4]]]}
>>> feats = [{"type": "Feature", "geometry": square}, {"type": "Feature", "geometry": {"type": "Point"}}]
>>> block, rest = plain_polygons("f.geojson", feats)
>>> block.zone(0).points, rest
(((47.3, 8.5), (47.3, 8.6), (47.4, 8.5)), [1])
"""

from __future__ import annotations

from itertools import chain
from operator import itemgetter
from typing import Any

import numpy as np

from avoidd.files.zones import PolygonBlock
from avoidd.geometry.bulk import IntArray
from avoidd.geometry.measurement import FloatArray

_PAIR = itemgetter(0, 1)


def plain_polygons(source: str, features: list[Any]) -> tuple[PolygonBlock | None, list[int]]:
    """The checked plain exclusion Polygons of `features` as a block, and the indices of every other Feature."""
    cand: list[int] = []
    rings: list[list[Any]] = []
    rest: list[int] = []
    for i, f in enumerate(features):
        if type(f) is dict:
            g, props = f.get("geometry"), f.get("properties")
            if (
                type(g) is dict
                and g.get("type") == "Polygon"
                and (props is None or (type(props) is dict and props.get("inclusion", False) is False))
            ):
                c = g.get("coordinates")
                if type(c) is list and c and type(c[0]) is list:
                    cand.append(i)
                    rings.append(c[0])
                    continue
        rest.append(i)
    lonlat = _numbers(rings)
    if lonlat is None:
        return None, list(range(len(features)))
    sizes = np.fromiter(map(len, rings), dtype=np.int64, count=len(rings))
    starts = np.concatenate(([0], np.cumsum(sizes))).astype(np.int64)
    lon, lat = lonlat[:, 0], lonlat[:, 1]
    ring_of = np.repeat(np.arange(len(rings)), sizes)
    out_of_range = ~((lat >= -90.0) & (lat <= 90.0) & (lon >= -180.0) & (lon <= 180.0))
    good = (np.bincount(ring_of[out_of_range], minlength=len(rings)) == 0) & _three_distinct(lonlat, starts, ring_of)
    if not good.all():
        rest = sorted(rest + [cand[k] for k in np.flatnonzero(~good).tolist()])
        keep = np.repeat(good, sizes)
        lat, lon, sizes = lat[keep], lon[keep], sizes[good]
        starts = np.concatenate(([0], np.cumsum(sizes))).astype(np.int64)
        cand = [cand[k] for k in np.flatnonzero(good).tolist()]
    if not cand:
        return None, rest
    return PolygonBlock(source, np.column_stack([lat, lon]), starts, tuple(cand)), rest


def _numbers(rings: list[list[Any]]) -> FloatArray | None:
    """Every ring's positions as (first, second) rows, if every position is a list and both are int or float."""
    positions = list(chain.from_iterable(rings))
    if not positions:
        return np.zeros((0, 2))
    if set(map(type, positions)) != {list}:
        return None
    try:
        values = list(chain.from_iterable(map(_PAIR, positions)))  # a third value (an altitude) is ignored
    except IndexError:
        return None
    if not set(map(type, values)) <= {float, int}:  # not a bool, not a string NumPy would read
        return None
    try:
        return np.fromiter(values, dtype=np.float64, count=len(values)).reshape(-1, 2)
    except OverflowError:  # an integer past a float's range
        return None


def _three_distinct(xy: FloatArray, starts: IntArray, ring_of: IntArray) -> np.ndarray:
    """Per ring: at least 3 distinct positions (one other than its first, A, and another other than A and B).

    B is the first position other than A; a third distinct one is any position other than both.
    """
    m = len(starts) - 1
    out = np.zeros(m, dtype=bool)
    if not len(xy):
        return out
    a = xy[np.minimum(starts[:-1], len(xy) - 1)][ring_of]
    not_a = (xy != a).any(axis=1)
    idx_b = np.flatnonzero(not_a)
    if not len(idx_b):
        return out
    ring_b = ring_of[idx_b]
    pos = np.searchsorted(ring_b, np.arange(m))  # idx_b ascending, so ring_b is sorted
    has_b = np.zeros(m, dtype=bool)
    inside = pos < len(ring_b)
    has_b[inside] = ring_b[pos[inside]] == np.flatnonzero(inside)
    first_b = np.where(has_b, idx_b[np.minimum(pos, len(idx_b) - 1)], 0)
    third = not_a & has_b[ring_of] & (xy != xy[first_b[ring_of]]).any(axis=1)
    return np.bincount(ring_of[third], minlength=m) > 0
