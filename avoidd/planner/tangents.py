"""Common tangents between directed circles, and arcs along them (docs/planner.md, P3).

A directed circle is (centre, radius rho >= 0, direction s: +1 counter-clockwise, -1 clockwise);
a point is the circle of radius 0. Leaving A = (a, r_a, s_a) along its direction and arriving on
B = (b, r_b, s_b) along its, the tangent's left normal n satisfies n . (b - a) = s_b r_b - s_a r_a:

    k = (s_b r_b - s_a r_a) / |b - a|,  n = k e + sqrt(1 - k^2) e',  t = sqrt(1 - k^2) e - k e',

e = (b - a) / |b - a|, e' = e turned +90 degrees; it leaves at a - s_a r_a n, arrives at
b - s_b r_b n, has length |b - a| sqrt(1 - k^2), and exists iff |k| <= 1.

>>> t = tangent((0.0, 0.0), 1.0, 1, (10.0, 0.0), 1.0, 1)
>>> [round(v, 9) for v in t[:4]], round(t[4], 9)
([0.0, -1.0, 10.0, -1.0], 10.0)
"""

from __future__ import annotations

import math

import numpy as np

from avoidd.geometry.measurement import FloatArray

TWO_PI = 2.0 * math.pi
SWEEP_SNAP_M = 1e-6  # an arc shorter than this (or this short of a full turn, by rounding) has no length
K_ROUNDING = 1e-12  # |k| this far beyond 1 is rounding: a point on the circle (an arrival circle's goal), length 0


def tangent(
    a: tuple[float, float], ra: float, sa: int, b: tuple[float, float], rb: float, sb: int
) -> tuple[float, float, float, float, float] | None:
    """(px, py, qx, qy, length) of the tangent from A to B, or None when there is none."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    d = math.hypot(dx, dy)
    if d <= 0.0:
        return None
    k = (sb * rb - sa * ra) / d
    if abs(k) > 1.0 + K_ROUNDING:
        return None
    k = max(-1.0, min(1.0, k))
    ex, ey = dx / d, dy / d
    h = math.sqrt(max(0.0, 1.0 - k * k))
    nx, ny = k * ex - h * ey, k * ey + h * ex
    return (a[0] - sa * ra * nx, a[1] - sa * ra * ny, b[0] - sb * rb * nx, b[1] - sb * rb * ny, d * h)


def tangents(
    a: tuple[float, float],
    ra: float,
    sa: int,
    bx: FloatArray,
    by: FloatArray,
    rb: FloatArray,
    sb: FloatArray,
) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """`tangent` from one circle to many: (ok, px, py, qx, qy, length), arrays over the many."""
    dx, dy = bx - a[0], by - a[1]
    d = np.hypot(dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (sb * rb - sa * ra) / d
        ok = (d > 0.0) & (np.abs(k) <= 1.0 + K_ROUNDING)
        k = np.clip(k, -1.0, 1.0)
        ex, ey = dx / d, dy / d
    h = np.sqrt(np.clip(1.0 - k * k, 0.0, None))
    nx, ny = k * ex - h * ey, k * ey + h * ex
    return ok, a[0] - sa * ra * nx, a[1] - sa * ra * ny, bx - sb * rb * nx, by - sb * rb * ny, d * h


def sweep_rad(phi_in: float, phi_out: float, direction: int, radius_m: float) -> float:
    """The angle turned along a circle in `direction` from polar angle phi_in to phi_out, in [0, 2 pi)."""
    s = (direction * (phi_out - phi_in)) % TWO_PI
    if radius_m * s < SWEEP_SNAP_M or radius_m * (TWO_PI - s) < SWEEP_SNAP_M:
        return 0.0
    return s


def sweeps_rad(
    phi_in: float | FloatArray, phi_out: FloatArray, direction: int | FloatArray, radius_m: float | FloatArray
) -> FloatArray:
    """`sweep_rad` for many departure angles (and, element by element, many circles)."""
    s = (direction * (phi_out - phi_in)) % TWO_PI
    tiny = (radius_m * s < SWEEP_SNAP_M) | (radius_m * (TWO_PI - s) < SWEEP_SNAP_M)
    return np.where(tiny, 0.0, s)
