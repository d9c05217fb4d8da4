"""Cubic spline segments and the closest point on them (definitions 21, 34-36; section 5.2.1).

A segment is x(s) = a1 s^3 + b1 s^2 + c1 s + d1, y(s) = a2 s^3 + ... , s in [0, 1].

The closest point follows the thesis: quadratic minimisation (algorithm 1,
eq. 5.25-5.26) improves coarse estimates, then Newton's method on D'(s)
(eq. 5.29) converges. The thesis admits Newton can fail (figures 5.23-5.24);
here every answer is checked against a sampled bracket, and when Newton
diverges, leaves the segment or ends farther than the best sample, the
answer falls back to golden-section search on the bracket and says so
(`ClosestPoint.fallback`). It never fails silently.

>>> seg = CubicSegment((0.0, 0.0, 2.0, -1.0), (0.0, 0.0, 0.0, 1.0))  # the line y = 1, x from -1 to 1
>>> cp = seg.closest_point(0.25, 3.0)
>>> round(cp.s, 9), round(cp.distance, 9), cp.fallback
(0.625, 2.0, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from avoidd.geometry.measurement import FloatArray

QUAD_ITERATIONS = 10  # "ten iterations are usually enough" (section 5.2.1.1)
NEWTON_ITERATIONS = 30
BRACKET_SAMPLES = 16


@dataclass(frozen=True, slots=True)
class ClosestPoint:
    """The point C = H(s*) nearest to P, its distance |PC|, and whether the fallback found it."""

    s: float
    x: float
    y: float
    distance: float
    fallback: bool


@dataclass(frozen=True, slots=True)
class CubicSegment:
    """One segment of definition 35: coefficients (a, b, c, d) for x and for y."""

    cx: tuple[float, float, float, float]
    cy: tuple[float, float, float, float]

    def point(self, s: float) -> tuple[float, float]:
        """H(s) = K S0(s), S0 = [s^3, s^2, s, 1] (eq. 5.19)."""
        a, b, c, d = self.cx
        e, f, g, h = self.cy
        return (((a * s + b) * s + c) * s + d, ((e * s + f) * s + g) * s + h)

    def derivative(self, s: float) -> tuple[float, float]:
        """H'(s)."""
        a, b, c, _ = self.cx
        e, f, g, _ = self.cy
        return ((3 * a * s + 2 * b) * s + c, (3 * e * s + 2 * f) * s + g)

    def second_derivative(self, s: float) -> tuple[float, float]:
        """H''(s)."""
        return (6 * self.cx[0] * s + 2 * self.cx[1], 6 * self.cy[0] * s + 2 * self.cy[1])

    def sample(self, n: int) -> tuple[FloatArray, FloatArray]:
        """n + 1 points at s = 0, 1/n, ..., 1."""
        s = np.linspace(0.0, 1.0, n + 1)
        a, b, c, d = self.cx
        e, f, g, h = self.cy
        return (((a * s + b) * s + c) * s + d, ((e * s + f) * s + g) * s + h)

    def chord_error_bound(self, n: int) -> float:
        """Bound on the distance from the curve to its n-chord polyline: max|H''| / (8 n^2).

        |H''| is linear in s, so its maximum over [0, 1] is at an end.
        """
        m = max(math.hypot(*self.second_derivative(0.0)), math.hypot(*self.second_derivative(1.0)))
        return m / (8.0 * n * n)

    def squared_distance(self, s: float, px: float, py: float) -> float:
        """D(s) = (x(s) - x0)^2 + (y(s) - y0)^2 (eq. 5.20)."""
        x, y = self.point(s)
        return (x - px) ** 2 + (y - py) ** 2

    def closest_point(self, px: float, py: float) -> ClosestPoint:
        """s* minimising D(s) on [0, 1]: bracket, quadratic minimisation, Newton, with a checked fallback."""
        # Coarse bracket: the best of a few samples (guards against local minima).
        ss = np.linspace(0.0, 1.0, BRACKET_SAMPLES + 1)
        xs, ys = self.sample(BRACKET_SAMPLES)
        d2 = (xs - px) ** 2 + (ys - py) ** 2
        k = int(np.argmin(d2))
        lo = float(ss[max(k - 1, 0)])
        hi = float(ss[min(k + 1, BRACKET_SAMPLES)])
        best_sample = float(d2[k])
        s0 = quadratic_minimisation(self, px, py, lo, hi)
        s_star, ok = newton(self, px, py, s0, lo, hi)
        fallback = False
        if not ok or self.squared_distance(s_star, px, py) > best_sample * (1.0 + 1e-12) + 1e-18:
            s_star = golden_section(self, px, py, lo, hi)
            fallback = True
        x, y = self.point(s_star)
        return ClosestPoint(s_star, x, y, math.hypot(x - px, y - py), fallback)


def quadratic_minimisation(seg: CubicSegment, px: float, py: float, s_lo: float, s_hi: float) -> float:
    """Algorithm 1: fit P(s) through three estimates (eq. 5.25), move to its minimiser (eq. 5.26)."""
    est = [s_lo, 0.5 * (s_lo + s_hi), s_hi]
    vals = [seg.squared_distance(s, px, py) for s in est]
    for _ in range(QUAD_ITERATIONS):
        s1, s2, s3 = est
        d1, d2, d3 = vals
        den = (s2 - s3) * d1 + (s3 - s1) * d2 + (s1 - s2) * d3
        if den == 0.0:
            break
        num = (s2 * s2 - s3 * s3) * d1 + (s3 * s3 - s1 * s1) * d2 + (s1 * s1 - s2 * s2) * d3
        s_new = min(max(0.5 * num / den, s_lo), s_hi)  # forced back into the segment's range
        if any(abs(s_new - s) < 1e-15 for s in est):
            break  # the new estimate is already an estimate: stop (section 5.2.1.1)
        d_new = seg.squared_distance(s_new, px, py)
        cand = list(zip(est + [s_new], vals + [d_new], strict=True))
        cand.remove(max(cand, key=lambda c: c[1]))  # drop the estimate with the largest P(s)
        est = [c[0] for c in cand]
        vals = [c[1] for c in cand]
    return est[int(np.argmin(vals))]


def newton(seg: CubicSegment, px: float, py: float, s0: float, s_lo: float, s_hi: float) -> tuple[float, bool]:
    """Eq. 5.29: s <- s - D'(s) / D''(s), kept in [s_lo, s_hi]; (s, converged)."""
    s = s0
    for _ in range(NEWTON_ITERATIONS):
        x, y = seg.point(s)
        dx, dy = seg.derivative(s)
        ddx, ddy = seg.second_derivative(s)
        rx, ry = x - px, y - py
        d1 = 2.0 * (rx * dx + ry * dy)
        d2 = 2.0 * (dx * dx + dy * dy + rx * ddx + ry * ddy)
        if d2 <= 0.0 or not math.isfinite(d2):
            # Not a minimum here (figure 5.23): only an end point of the bracket can still be.
            return s, (s in (s_lo, s_hi) and d1 * (1 if s == s_lo else -1) >= 0.0)
        step = d1 / d2
        s_next = min(max(s - step, s_lo), s_hi)
        if abs(s_next - s) <= 1e-13:
            return s_next, True
        s = s_next
    return s, False


def golden_section(seg: CubicSegment, px: float, py: float, lo: float, hi: float) -> float:
    """Fallback minimiser of D(s) on [lo, hi]: golden-section search, then the better of it and the ends."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = seg.squared_distance(c, px, py), seg.squared_distance(d, px, py)
    for _ in range(80):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = seg.squared_distance(c, px, py)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = seg.squared_distance(d, px, py)
    return min((lo, hi, 0.5 * (a + b)), key=lambda s: seg.squared_distance(s, px, py))
