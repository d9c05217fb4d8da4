"""What one placed scan asserts: the free radius f(theta) and the shadow start s(theta) around its origin.

Docs/range_sensing.md, sections 1 and 2. Around the sensor's origin x_s, in
world directions theta (CCW from east), the scan asserts

    F = {(rho, theta) : rho < f(theta)}   free space seen,
    S = {(rho, theta) : s(theta) <= rho <= R}   its shadows (the observed obstacles),

with f = d - e for a return, R - e for nothing within range, 0 where nothing
is asserted, and s = d - e for a return, infinity elsewhere. Both are
piecewise constant on intervals of direction (each sector's wedge, and the
gaps of no information beside and between them); `ScanClaims` keeps them as
a table and answers, for many angular spans at once, the least f and the
least s over each span widened by the angular error a (the min-filter that
makes a rotation error of up to a harmless), by a sparse table over the
doubled circle: O(1) a span.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from avoidd.geometry.measurement import FloatArray
from avoidd.sensing.pose import Pose
from avoidd.sensing.scan import OVERLAP_TOLERANCE_RAD, RangeScan, ScanFrame
from avoidd.sensing.source import Beam, SourceModel

TWO_PI = 2.0 * math.pi
SPAN_MARGIN_RAD = 1e-9  # every span is widened by this, so a span ending on a boundary takes both sides
ARC_STEP_RAD = math.radians(2.0)  # the polygons of `free_region` / `shadow_region` use chords of at most this
LOOKUP_BINS = 4096  # directions are looked up in bins of 2 pi / 4096 (0.09 deg), each span out to whole bins


def sensor_pose(vehicle: Pose, source: SourceModel, frame: ScanFrame) -> tuple[float, float, float]:
    """(x, y, direction offset) of the sensor: the mounting applied to the vehicle's pose.

    A body-frame scan's directions are turned by the vehicle's heading and the
    mounting's yaw; a world-frame scan's are already world directions.
    """
    c, s = math.cos(vehicle.heading_rad), math.sin(vehicle.heading_rad)
    fwd, left = source.offset_m
    x = vehicle.x_m + c * fwd - s * left
    y = vehicle.y_m + s * fwd + c * left
    turn = vehicle.heading_rad + source.yaw_offset_rad if frame is ScanFrame.BODY else 0.0
    return x, y, turn


@dataclass(frozen=True)
class ScanClaims:
    """The assertions of one scan placed at (x_m, y_m): per direction interval, its free radius and shadow start.

    starts_rad is increasing from base_rad, over one turn; interval k runs
    from starts_rad[k] to starts_rad[k + 1] (the last to base_rad + 2 pi).
    """

    x_m: float
    y_m: float
    time_s: float
    max_range_m: float
    angle_error_rad: float
    position_error_m: float
    starts_rad: FloatArray
    free_m: FloatArray
    shadow_m: FloatArray
    _table: FloatArray = field(init=False, repr=False, compare=False)
    _first: np.ndarray = field(init=False, repr=False, compare=False)
    _last: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Per bin edge e_b = b 2 pi / LOOKUP_BINS, the last interval starting at or before it (the one holding
        # it): interval k is first so for the edge ceil(start_k / bin). A span from bin b0 to bin b1 then
        # covers at least its own intervals from the one holding e_b0 to the one holding e_(b1 + 1) (a least
        # value over more intervals is only more conservative).
        rel = self.starts_rad - self.starts_rad[0]
        at = np.zeros(LOOKUP_BINS + 2, dtype=np.intp)
        np.maximum.at(at, np.minimum(np.ceil(rel * (LOOKUP_BINS / TWO_PI)).astype(np.intp), LOOKUP_BINS + 1),
                      np.arange(len(rel)))  # fmt: skip
        holder = np.maximum.accumulate(at)
        object.__setattr__(self, "_first", holder[:LOOKUP_BINS])
        object.__setattr__(self, "_last", holder[1 : LOOKUP_BINS + 1])
        most_free = np.where(np.isinf(self.free_m), np.inf, -self.free_m)  # neutral where free is (zero width)
        object.__setattr__(self, "_table", _sparse_table(np.column_stack([self.free_m, self.shadow_m, most_free])))

    @property
    def base_rad(self) -> float:
        return float(self.starts_rad[0])

    @property
    def any_free(self) -> bool:
        return bool(np.any(self.free_m[np.isfinite(self.free_m)] > 0.0))

    @property
    def any_shadow(self) -> bool:
        return bool(np.isfinite(self.shadow_m).any())

    def least_over(self, centre_rad: FloatArray, half_rad: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(least f, least s) over each span [centre - half, centre + half], widened by a (and a rounding margin)."""
        least = self.extremes_over(centre_rad, half_rad)
        return least[:, 0], least[:, 1]

    def extremes_over(self, centre_rad: FloatArray, half_rad: FloatArray) -> FloatArray:
        """Per span (as `least_over`), the columns: least f, least s, and minus the greatest f.

        The span is taken out to whole lookup bins, so these are over at least the span: the least values
        no greater, the greatest no smaller, than over the span itself (both the conservative way).
        """
        m = len(self.starts_rad)
        half = half_rad + (self.angle_error_rad + SPAN_MARGIN_RAD)
        full = half >= math.pi
        scale = LOOKUP_BINS / TWO_PI
        lo = np.mod(centre_rad - half - self.base_rad, TWO_PI) * scale
        b0 = np.minimum(lo.astype(np.intp), LOOKUP_BINS - 1)
        b1 = (lo + 2.0 * scale * half).astype(np.intp)
        wraps = b1 >= LOOKUP_BINS
        i0 = self._first[b0]
        i1 = self._last[np.where(wraps, b1 - LOOKUP_BINS, b1) % LOOKUP_BINS] + np.where(wraps, m, 0)
        i0[full] = 0
        i1[full] = m - 1
        return _range_min(self._table, i0, np.minimum(i1, i0 + m - 1))

    def outline(self) -> ScanOutline:
        """What the scan asserts without the lookup tables (a light value to keep, for plots)."""
        return ScanOutline(self.x_m, self.y_m, self.max_range_m, self.starts_rad, self.free_m, self.shadow_m)

    def free_region(self) -> BaseGeometry:
        """F as a polygon inside it (see `ScanOutline.free_region`)."""
        return self.outline().free_region()

    def shadow_region(self) -> BaseGeometry:
        """S as a polygon containing it (see `ScanOutline.shadow_region`)."""
        return self.outline().shadow_region()


@dataclass(frozen=True)
class ScanOutline:
    """A placed scan's intervals of direction and their free radius and shadow start, as polygons on demand."""

    x_m: float
    y_m: float
    max_range_m: float
    starts_rad: FloatArray
    free_m: FloatArray
    shadow_m: FloatArray

    @property
    def base_rad(self) -> float:
        return float(self.starts_rad[0])

    def free_region(self) -> BaseGeometry:
        """F as a polygon inside it (chords of at most ARC_STEP_RAD inscribed in its arcs), for plots and tests."""
        parts = []
        for a, b, f in self._intervals(self.free_m):
            if f > 0.0:
                parts.append(self._sector(a, b, 0.0, f, outer=False))
        return shapely.union_all(parts) if parts else shapely.Polygon()

    def shadow_region(self) -> BaseGeometry:
        """S as a polygon containing it (outer arc circumscribed, inner chords inside the arc), for plots and tests."""
        parts = []
        for a, b, s in self._intervals(self.shadow_m):
            if s <= self.max_range_m:
                parts.append(self._sector(a, b, s, self.max_range_m, outer=True))
        return shapely.union_all(parts) if parts else shapely.Polygon()

    def _intervals(self, values: FloatArray) -> list[tuple[float, float, float]]:
        ends = np.r_[self.starts_rad[1:], self.base_rad + TWO_PI]
        return [
            (float(a), float(b), float(v))
            for a, b, v in zip(self.starts_rad, ends, values, strict=True)
            if b > a and math.isfinite(v)
        ]

    def _sector(self, a: float, b: float, r0: float, r1: float, outer: bool) -> BaseGeometry:
        """The annular sector a..b, r0..r1: chords inside the arcs, or (outer) the far arc circumscribed."""
        n = max(1, math.ceil((b - a) / ARC_STEP_RAD))
        t = np.linspace(a, b, n + 1)
        far_r = r1 / math.cos(0.5 * (b - a) / n) if outer else r1
        ox, oy = self.x_m, self.y_m
        far = np.column_stack([ox + far_r * np.cos(t), oy + far_r * np.sin(t)])
        inner = np.column_stack([ox + r0 * np.cos(t), oy + r0 * np.sin(t)])[::-1]
        near = np.array([[ox, oy]]) if r0 <= 0.0 else inner
        return shapely.make_valid(shapely.polygons(np.vstack([far, near])))


def _sparse_table(values: FloatArray) -> FloatArray:
    """Level k, row i: the least of rows i .. i + 2^k - 1 of the doubled circle's values (inf past its end)."""
    v = np.concatenate([values, values])
    n = len(v)
    levels = [v]
    k = 1
    while 2 * k <= n:
        prev = levels[-1]
        nxt = np.full_like(v, np.inf)
        nxt[: n - k] = np.minimum(prev[: n - k], prev[k:])
        levels.append(nxt)
        k *= 2
    return np.stack(levels)


def _range_min(table: FloatArray, i0: np.ndarray, i1: np.ndarray) -> FloatArray:
    """Per pair of inclusive ranges i0 .. i1 on the doubled circle, the least row (O(1): two overlapping blocks)."""
    levels, rows, cols = table.shape
    flat = table.reshape(levels * rows, cols)
    length = np.maximum(i1 - i0 + 1, 1)
    k = np.minimum(np.frexp(length)[1] - 1, levels - 1)  # floor(log2(length))
    first = flat.take(k * rows + i0, axis=0)
    second = flat.take(k * rows + np.maximum(i1 - (1 << k) + 1, i0), axis=0)
    return np.minimum(first, second)


def claims_of(
    scan: RangeScan, source: SourceModel, vehicle: Pose, speed_m_s: float, turn_rate_rad_s: float
) -> ScanClaims:
    """The assertions of `scan` (semantics of `source`) taken when the vehicle was at `vehicle`.

    speed_m_s and turn_rate_rad_s turn the source's timing error into the
    position and angle errors (docs/range_sensing.md, section 4).
    """
    x, y, turn = sensor_pose(vehicle, source, scan.frame)
    e = source.range_error_m
    centre = np.mod(np.asarray(scan.angles_rad, dtype=float) + turn, TWO_PI)
    order = np.argsort(centre, kind="stable")
    centre = centre[order]
    width = np.asarray(scan.widths_rad, dtype=float)[order]
    dist = scan.distance_array()[order]  # NaN for no information
    ray = source.beam is Beam.RAY
    half = np.minimum(source.beam_half_width_rad, 0.5 * width) if ray else 0.5 * width
    clear = dist == np.inf
    ret = (dist >= scan.min_range_m) & (dist <= scan.max_range_m)  # NaN, below min and above max: nothing
    shadow_read = np.where(ret, np.maximum(dist - e, 0.0), np.inf)
    free_read = np.where(clear, max(scan.max_range_m - e, 0.0), 0.0)
    if source.beam is not Beam.POINTS:
        free_read = np.where(ret, shadow_read, free_read)
    base = float(centre[0] - 0.5 * width[0])
    # Per sector four intervals: the gap before its wedge, the wedge, the gap after, the gap to the next sector.
    a, b = centre - 0.5 * width, centre + 0.5 * width
    wa, wb = centre - half, centre + half
    nxt = np.r_[a[1:], base + TWO_PI]
    s0 = np.column_stack([a, wa, wb, b])
    s1 = np.column_stack([wa, wb, b, np.maximum(nxt, b)])
    zero = s1 - s0 <= OVERLAP_TOLERANCE_RAD  # rounding, as the scan's own layout allows it
    no_f, no_s = np.zeros_like(free_read), np.full_like(shadow_read, np.inf)
    fv = np.column_stack([no_f, free_read, no_f, no_f])
    sv = np.column_stack([no_s, shadow_read, no_s, no_s])
    # A zero-width interval is neutral for the least value, except a true ray's own direction,
    # whose shadow is a half-line: every span that holds it meets it. Gaps narrower than the scan's layout
    # tolerance are rounding between touching sectors (1e-16 rad where c + w / 2 and the next c' - w / 2
    # round apart): taken as no gap, else every cell across a sector boundary would read "no information".
    fv = np.where(zero, np.inf, fv)
    sv = np.where(zero & np.array([True, False, True, True]), np.inf, sv)
    starts = s0.ravel()
    st = np.maximum.accumulate(starts - base) + base  # monotone despite rounding
    return ScanClaims(
        x,
        y,
        scan.time_s,
        scan.max_range_m,
        source.angle_bound_rad(turn_rate_rad_s),
        source.position_bound_m(speed_m_s),
        st,
        fv.ravel(),
        sv.ravel(),
    )
