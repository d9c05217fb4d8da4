"""Distances and point-in-set tests on plain coordinates (definition 9, eq. 3.8).

Vectorised over the edges of one polygon with NumPy; no geometry objects here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def point_segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """d(P, [A, B]) = |P - (A + clamp(t) (B - A))| with t the projection parameter."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0.0 else ((px - ax) * dx + (py - ay) * dy) / den
    t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


class EdgeSet:
    """The edges of a closed ring (or an open chain) as arrays, for fast nearest-edge queries."""

    __slots__ = ("ax", "ay", "dx", "dy", "inv_len2", "count")

    def __init__(self, xs: FloatArray, ys: FloatArray, closed: bool) -> None:
        if closed:
            bx, by = np.roll(xs, -1), np.roll(ys, -1)
            ax, ay = xs, ys
        else:
            ax, ay, bx, by = xs[:-1], ys[:-1], xs[1:], ys[1:]
        self.ax = np.ascontiguousarray(ax, dtype=np.float64)
        self.ay = np.ascontiguousarray(ay, dtype=np.float64)
        self.dx = np.ascontiguousarray(bx - ax, dtype=np.float64)
        self.dy = np.ascontiguousarray(by - ay, dtype=np.float64)
        len2 = self.dx * self.dx + self.dy * self.dy
        with np.errstate(divide="ignore"):
            self.inv_len2 = np.where(len2 > 0.0, 1.0 / np.where(len2 > 0.0, len2, 1.0), 0.0)
        self.count = int(self.ax.shape[0])

    def nearest(self, px: float, py: float) -> tuple[float, float, float, int]:
        """(distance, closest x, closest y, edge index) from P to the nearest edge."""
        rx = px - self.ax
        ry = py - self.ay
        t = np.clip((rx * self.dx + ry * self.dy) * self.inv_len2, 0.0, 1.0)
        qx = self.ax + t * self.dx
        qy = self.ay + t * self.dy
        d2 = (px - qx) ** 2 + (py - qy) ** 2
        i = int(np.argmin(d2))
        return math.sqrt(float(d2[i])), float(qx[i]), float(qy[i]), i

    def distance(self, px: float, py: float) -> float:
        """min over edges of d(P, edge)."""
        rx = px - self.ax
        ry = py - self.ay
        t = np.clip((rx * self.dx + ry * self.dy) * self.inv_len2, 0.0, 1.0)
        ex = rx - t * self.dx
        ey = ry - t * self.dy
        return math.sqrt(float(np.min(ex * ex + ey * ey)))


def ring_contains(xs: FloatArray, ys: FloatArray, px: float, py: float) -> bool:
    """Even-odd (crossing number) point-in-ring test; boundary points may go either way."""
    xj = np.roll(xs, 1)
    yj = np.roll(ys, 1)
    crosses = (ys > py) != (yj > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = (xj - xs) * (py - ys) / (yj - ys) + xs
    return bool(np.count_nonzero(crosses & (px < x_at)) % 2)


def signed_area(xs: FloatArray, ys: FloatArray) -> float:
    """Shoelace formula: positive for a counter-clockwise ring."""
    return 0.5 * float(np.sum(xs * np.roll(ys, -1) - np.roll(xs, -1) * ys))
