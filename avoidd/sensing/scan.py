"""One range scan as a value: per-sector distances, directions and widths in the core's frame, its range, its time.

What each reading asserts is in docs/range_sensing.md, section 1: `None` is no
information (MAVLink's UINT16_MAX), `math.inf` nothing within range (MAVLink's
max_distance + 1), a finite d a return at d metres (ignored when below
`min_range_m` or above `max_range_m`). Directions are radians counter-clockwise,
from the vehicle's nose (`ScanFrame.BODY`) or from east (`ScanFrame.WORLD`);
the daemon and the emulator convert MAVLink's clockwise degrees once, at the
boundary. The constructor rejects what could make a false assertion (NaN,
wrong lengths, an unknown frame, an absurd increment) with a one-line
`ScanError` naming the field.

>>> s = RangeScan("lidar", 1.5, ScanFrame.BODY, (0.0, math.pi / 2), (math.pi / 2, math.pi / 2), (12.0, None), 0.2, 40.0)
>>> s.readings()
('return', 'none')
>>> RangeScan("lidar", 1.5, "up", (0.0,), (0.1,), (1.0,), 0.2, 40.0)
Traceback (most recent call last):
...
avoidd.sensing.scan.ScanError: scan from lidar: frame: must be one of body, world, got 'up'
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from avoidd.errors import InputError

MAX_SECTORS = 3600  # a 0.1 degree lidar; OBSTACLE_DISTANCE carries 72
# The farthest range OBSTACLE_DISTANCE and DISTANCE_SENSOR carry: centimetres in 16 bits, with max_distance + 1
# ("nothing within range") still below UINT16_MAX ("no information").
MAVLINK_MAX_RANGE_M = (65535 - 2) / 100.0
MIN_WIDTH_RAD = 1e-5  # narrower sectors are an absurd increment (5.7e-4 degrees)
OVERLAP_TOLERANCE_RAD = 1e-6  # adjacent sectors may overlap by rounding, no more


class ScanError(InputError):
    """A scan that cannot be used: nothing is asserted from it (docs/range_sensing.md, section 1)."""


class ScanFrame(Enum):
    """Where a scan's directions are measured from (counter-clockwise, radians)."""

    BODY = "body"  # from the vehicle's nose: MAV_FRAME_BODY_FRD, turned counter-clockwise
    WORLD = "world"  # from east: MAV_FRAME_LOCAL_NED's "from north", turned


def _finite(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class RangeScan:
    """A scan as received: sector j looks along angles_rad[j] over widths_rad[j] and read distances_m[j].

    `source` names the sensor (it selects the `SourceModel`), `time_s` is the
    sensor's own clock (mapped onto the telemetry clock when the scan is placed).
    """

    source: str
    time_s: float
    frame: ScanFrame
    angles_rad: tuple[float, ...]
    widths_rad: tuple[float, ...]
    distances_m: tuple[float | None, ...]
    min_range_m: float
    max_range_m: float

    def __post_init__(self) -> None:
        def fail(field: str, message: str) -> ScanError:
            return ScanError(f"scan from {self.source}", f"{field}: {message}")

        if not isinstance(self.source, str) or not self.source:
            raise ScanError("scan", f"source: must be a non-empty name, got {self.source!r}")
        if not isinstance(self.frame, ScanFrame):
            try:
                object.__setattr__(self, "frame", ScanFrame(self.frame))
            except ValueError:
                names = ", ".join(f.value for f in ScanFrame)
                raise fail("frame", f"must be one of {names}, got {self.frame!r}") from None
        if not _finite(self.time_s):
            raise fail("time_s", f"must be a finite number, got {self.time_s!r}")
        for name in ("angles_rad", "widths_rad", "distances_m"):
            v = getattr(self, name)
            if not isinstance(v, (tuple, list)):
                raise fail(name, f"must be a sequence, got {type(v).__name__}")
            object.__setattr__(self, name, tuple(v))
        n = len(self.distances_m)
        if not 1 <= n <= MAX_SECTORS:
            raise fail("distances_m", f"must hold 1 to {MAX_SECTORS} sectors, got {n}")
        if len(self.angles_rad) != n or len(self.widths_rad) != n:
            raise fail(
                "angles_rad",
                f"{len(self.angles_rad)} angles and {len(self.widths_rad)} widths for {n} distances (wrong lengths)",
            )
        try:
            angles = np.asarray(self.angles_rad, dtype=float)
            widths = np.asarray(self.widths_rad, dtype=float)
        except (TypeError, ValueError):
            raise fail("angles_rad", "angles and widths must be numbers") from None
        bad = np.flatnonzero(~np.isfinite(angles))
        if len(bad):
            raise fail(f"angles_rad[{bad[0]}]", f"must be a finite number, got {self.angles_rad[bad[0]]!r}")
        bad = np.flatnonzero(~(np.isfinite(widths) & (widths >= MIN_WIDTH_RAD) & (widths <= math.pi)))
        if len(bad):
            w = self.widths_rad[bad[0]]
            raise fail(f"widths_rad[{bad[0]}]", f"must be in [{MIN_WIDTH_RAD:g}, pi] rad, got {w!r} (absurd increment)")
        for j, d in enumerate(self.distances_m):
            if d is None:
                continue
            if isinstance(d, bool) or not isinstance(d, (int, float)) or not d >= 0.0:  # NaN fails d >= 0
                raise fail(f"distances_m[{j}]", f"must be None, inf or a distance >= 0, got {d!r}")
        if not _finite(self.min_range_m) or self.min_range_m < 0.0:
            raise fail("min_range_m", f"must be a finite number >= 0, got {self.min_range_m!r}")
        if not _finite(self.max_range_m) or self.max_range_m <= self.min_range_m:
            raise fail("max_range_m", f"must be finite and above min_range_m, got {self.max_range_m!r}")
        self._check_layout(fail)
        object.__setattr__(self, "angles_rad", tuple(float(a) for a in self.angles_rad))
        object.__setattr__(self, "widths_rad", tuple(float(w) for w in self.widths_rad))

    def _check_layout(self, fail: Callable[[str, str], ScanError]) -> None:
        """Sectors may touch but not overlap, and together span at most one turn."""
        angles = np.mod(np.asarray(self.angles_rad, dtype=float), 2.0 * math.pi)
        widths = np.asarray(self.widths_rad, dtype=float)
        order = np.argsort(angles, kind="stable")
        starts = angles[order] - 0.5 * widths[order]
        ends = starts + widths[order]
        total = float(widths.sum())
        bad = total > 2.0 * math.pi + OVERLAP_TOLERANCE_RAD or bool(
            np.any(ends[:-1] > starts[1:] + OVERLAP_TOLERANCE_RAD)
        )
        if len(order) > 1:
            bad = bad or float(ends[-1]) > float(starts[0]) + 2.0 * math.pi + OVERLAP_TOLERANCE_RAD
        if bad:
            raise fail(
                "widths_rad",
                f"sectors overlap or span more than a turn (total {math.degrees(total):.4g} deg; absurd increment)",
            )

    def distance_array(self) -> np.ndarray:
        """The distances as floats, NaN for no information."""
        return np.array([math.nan if d is None else d for d in self.distances_m], dtype=float)

    def readings(self) -> tuple[str, ...]:
        """Per sector: 'none' (no information or ignored), 'clear' (nothing within range) or 'return'."""
        out = []
        for d in self.distances_m:
            if d is None or (math.isfinite(d) and not self.min_range_m <= d <= self.max_range_m):
                out.append("none")
            elif d == math.inf:
                out.append("clear")
            else:
                out.append("return")
        return tuple(out)


def uniform_scan(
    source: str,
    time_s: float,
    frame: ScanFrame,
    first_angle_rad: float,
    increment_rad: float,
    distances_m: tuple[float | None, ...] | list[float | None],
    min_range_m: float,
    max_range_m: float,
) -> RangeScan:
    """The scan of equal sectors first_angle + j increment, each |increment| wide (OBSTACLE_DISTANCE's layout).

    A negative increment runs clockwise. An increment that is not finite, too
    small or wider than the scan allows is rejected like any other bad field.
    """
    if not _finite(increment_rad) or abs(increment_rad) < MIN_WIDTH_RAD:
        raise ScanError(
            f"scan from {source}",
            f"increment_rad: must be at least {MIN_WIDTH_RAD:g} rad in size, got {increment_rad!r}",
        )
    if not _finite(first_angle_rad):
        raise ScanError(f"scan from {source}", f"first_angle_rad: must be a finite number, got {first_angle_rad!r}")
    n = len(distances_m)
    angles = tuple(first_angle_rad + j * increment_rad for j in range(n))
    return RangeScan(
        source, time_s, frame, angles, (abs(increment_rad),) * n, tuple(distances_m), min_range_m, max_range_m
    )
