"""Pure geometry: obstacles, distances, convex partition, splines."""

from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Spline, Wall, spline_from_coefficients
from avoidd.geometry.partition import convex_partition
from avoidd.geometry.spline import ClosestPoint, CubicSegment

__all__ = [
    "Circle",
    "ClosestPoint",
    "CubicSegment",
    "Obstacle",
    "Polygon",
    "Spline",
    "Wall",
    "convex_partition",
    "spline_from_coefficients",
]
