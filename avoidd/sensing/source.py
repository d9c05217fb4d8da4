"""What a source's readings assert, and how it is mounted: a per-source setting with a safe default.

The same message means different things from different sensors
(docs/range_sensing.md, section 1): a dense lidar's OBSTACLE_DISTANCE sector
is the minimum over the sector (`Beam.SECTOR`); ArduPilot's simulated
proximity casts one ray along each sector's centre line (`Beam.RAY`, with
the beam's half-width, 0 for a true ray); OBSTACLE_DISTANCE_3D carries
obstacle points and asserts no free space (`Beam.POINTS`). The default is
`Beam.RAY` with a zero half-width: it asserts no free area at all, only
obstacles, so a source asserts more only when it is configured to.

>>> SourceModel().beam, SourceModel().beam_half_width_rad
(<Beam.RAY: 'ray'>, 0.0)
>>> SourceModel(beam=Beam.SECTOR, range_error_m=-1.0)
Traceback (most recent call last):
...
avoidd.errors.InputError: source: range_error_m: must be a finite number >= 0, got -1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from avoidd.errors import InputError


class Beam(Enum):
    """What one reading covers (docs/range_sensing.md, section 1)."""

    SECTOR = "sector"  # the minimum over every ray of the sector: free and shadow over its whole width
    RAY = "ray"  # one beam of beam_half_width_rad around the sector's centre line; the rest asserts nothing
    POINTS = "points"  # an obstacle point in the span; nothing asserted free


@dataclass(frozen=True)
class SourceModel:
    """One source's semantics, its error bounds and its mounting on the vehicle.

    range_error_m bounds |reported - true| distance (returns are widened
    towards the vehicle by it); angle_error_rad bounds the scan's rotation
    error (heading, mounting); position_error_m bounds where the sensor was
    against where the scan is placed; time_error_s bounds the error of the
    sensor's time mapped onto the telemetry clock (it adds U dt and
    omega_max dt to the position and angle errors); min_latency_s is the
    least time from a scan being taken to its arrival (the clock map's
    offset), and telemetry_clock says the sensor stamps its scans on the
    telemetry clock itself (ArduPilot's proximity: time_boot_ms), so that
    no map is needed. yaw_offset_rad turns the
    sensor's directions counter-clockwise from the vehicle's nose, offset_m
    is its position (forward, left) in metres on the vehicle.
    """

    beam: Beam = Beam.RAY
    beam_half_width_rad: float = 0.0
    range_error_m: float = 0.0
    angle_error_rad: float = 0.0
    position_error_m: float = 0.0
    time_error_s: float = 0.0
    min_latency_s: float = 0.0
    telemetry_clock: bool = False
    yaw_offset_rad: float = 0.0
    offset_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if isinstance(self.beam, str):
            try:
                object.__setattr__(self, "beam", Beam(self.beam))
            except ValueError:
                names = ", ".join(b.value for b in Beam)
                raise InputError("source", f"beam: must be one of {names}, got {self.beam!r}") from None
        if not isinstance(self.beam, Beam):
            raise InputError("source", f"beam: must be a Beam, got {self.beam!r}")
        for name in (
            "beam_half_width_rad",
            "range_error_m",
            "angle_error_rad",
            "position_error_m",
            "time_error_s",
            "min_latency_s",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0.0):
                raise InputError("source", f"{name}: must be a finite number >= 0, got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.beam_half_width_rad > 0.5 * math.pi:
            raise InputError("source", f"beam_half_width_rad: must be at most pi / 2, got {self.beam_half_width_rad!r}")
        if self.angle_error_rad >= 0.25 * math.pi:
            raise InputError("source", f"angle_error_rad: must be below pi / 4, got {self.angle_error_rad!r}")
        if not isinstance(self.telemetry_clock, bool):
            raise InputError("source", f"telemetry_clock: must be true or false, got {self.telemetry_clock!r}")
        yaw = self.yaw_offset_rad
        if not (isinstance(yaw, (int, float)) and not isinstance(yaw, bool) and math.isfinite(yaw)):
            raise InputError("source", f"yaw_offset_rad: must be a finite number, got {yaw!r}")
        off = self.offset_m
        if len(off) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in off):
            raise InputError("source", f"offset_m: must be two finite numbers [forward, left], got {off!r}")
        object.__setattr__(self, "offset_m", (float(off[0]), float(off[1])))

    def half_width(self, width_rad: float) -> float:
        """The half-width of the wedge a reading of a sector `width_rad` wide asserts over."""
        if self.beam is Beam.RAY:
            return min(self.beam_half_width_rad, 0.5 * width_rad)
        return 0.5 * width_rad

    def position_bound_m(self, speed_m_s: float) -> float:
        """p: the position error of a placed scan, the timing error's U dt included."""
        return self.position_error_m + speed_m_s * self.time_error_s

    def angle_bound_rad(self, turn_rate_rad_s: float) -> float:
        """a: the angular error of a placed scan, the timing error's omega_max dt included."""
        return self.angle_error_rad + turn_rate_rad_s * self.time_error_s


DENSE_LIDAR = SourceModel(beam=Beam.SECTOR)  # a sector is the minimum over it (a lidar's OBSTACLE_DISTANCE)
