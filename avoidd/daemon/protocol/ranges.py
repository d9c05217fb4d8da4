"""Range messages made `RangeScan` values, once, at the MAVLink boundary (docs/range_sensing.md, sections 7 and 9).

OBSTACLE_DISTANCE (330): element j looks along angle_offset + j increment degrees, clockwise from the
nose (MAV_FRAME_BODY_FRD) or from north (MAV_FRAME_LOCAL_NED, and MAV_FRAME_GLOBAL, the message's
"north aligned" default), |increment| wide, `increment_f` over `increment` when it is set. The core's
angle is counter-clockwise in radians: -radians(cw) from the nose, pi / 2 - radians(cw) from east.
Distances are centimetres: UINT16_MAX is no information (None), max_distance + 1 nothing within range
(inf); below min_distance the core ignores it. The elements used are the first min(72, 360 / |increment|);
the rest must be UINT16_MAX (a value there is a wrong length). time_usec is the sensor's time.

DISTANCE_SENSOR (132): one reading, orientation MAV_SENSOR_ROTATION_NONE .. YAW_315 the sector centred
45 k degrees clockwise from the nose, 45 degrees wide (ArduPilot's proximity sectors); the readings of one
component and one time_boot_ms are one scan (`DistanceSensorGroups`: the group is handed over when all 8
orientations are in or the next time_boot_ms begins). Other orientations (up, down, pitched: id 19 and
the downward rangefinder) are not horizontal ranges: ignored and counted. A reading at or above its
max_distance is nothing within range.

OBSTACLE_DISTANCE_3D (11037, MAV_FRAME_BODY_FRD only: x forward, y right): obstacle points, asserting no free
space (`Beam.POINTS`). The points of one component and one time_boot_ms are one scan (`PointGroups`,
handed over when the next time_boot_ms begins), binned into POINT_BIN_DEG sectors around the nose, each
reading the least horizontal distance of its points (the point is then in its sector's shadow). Every
point is an obstacle whatever its height: a depth camera's ground points are its driver's to filter.

A message that cannot be a scan becomes a `BadScan` (its kind and the one-line reason): counted by the
daemon and logged once per kind; nothing is ever asserted from it.

>>> from pymavlink.dialects.v20 import ardupilotmega as mavlink
>>> m = mavlink.MAVLink_obstacle_distance_message(0, 0, [500, 65535] + [65535] * 70, 0, 20, 4001, 180.0, 0.0, 12)
>>> s = obstacle_distance_scan(m, "1:158")
>>> len(s.distances_m), s.distances_m[0], round(s.angles_rad[1], 6), s.frame.value
(2, 5.0, -3.141593, 'body')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.sensing.scan import RangeScan, ScanError, ScanFrame

UINT16_MAX = 65535
OD_LEN = 72  # OBSTACLE_DISTANCE's distances[]
BODY_FRAMES = {mavlink.MAV_FRAME_BODY_FRD}
NORTH_FRAMES = {mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_GLOBAL}
SECTOR_ORIENTATIONS = 8  # MAV_SENSOR_ROTATION_NONE (0) .. YAW_315 (7)
SECTOR_DEG = 45.0
RANGE_MESSAGES = ("OBSTACLE_DISTANCE", "DISTANCE_SENSOR", "OBSTACLE_DISTANCE_3D")
POINT_BIN_DEG = 1.0  # OBSTACLE_DISTANCE_3D's points binned by direction


@dataclass(frozen=True, slots=True)
class ScanReceived:
    """A scan decoded from `message` (the core's frame); `source` is "sysid:compid message"."""

    scan: RangeScan
    message: str


@dataclass(frozen=True, slots=True)
class BadScan:
    """A range message dropped: `kind` (nan, wrong_length, frame, increment, system, range, ...) and why."""

    message: str
    kind: str
    reason: str
    source: str


def source_name(sysid: int, compid: int, message: str) -> str:
    """The scan's source: the sender and the message (one component may send both kinds, each its own meaning)."""
    return f"{sysid}:{compid} {message.lower()}"


def _kind(e: ScanError) -> str:
    text = e.message
    for key, kind in (
        ("NaN", "nan"),
        ("nan", "nan"),
        ("wrong lengths", "wrong_length"),
        ("increment", "increment"),
        ("empty", "empty"),
    ):
        if key in text:
            return kind
    return text.split(":", 1)[0].split("[", 1)[0]


def obstacle_distance_scan(m: mavlink.MAVLink_message, source: str) -> RangeScan:
    """OBSTACLE_DISTANCE as a RangeScan (see the module's docstring); ScanError when it cannot be one."""
    where = f"OBSTACLE_DISTANCE from {source}"
    if m.frame in BODY_FRAMES:
        frame, zero_rad = ScanFrame.BODY, 0.0
    elif m.frame in NORTH_FRAMES:
        frame, zero_rad = ScanFrame.WORLD, 0.5 * math.pi
    else:
        raise ScanError(where, f"frame: {m.frame} is not MAV_FRAME_BODY_FRD (12) or MAV_FRAME_LOCAL_NED (1)")
    inc_f, off = float(m.increment_f), float(m.angle_offset)
    if not (math.isfinite(inc_f) and math.isfinite(off)):
        raise ScanError(where, f"increment_f / angle_offset: NaN or infinite ({inc_f!r}, {off!r})")
    inc_deg = inc_f if inc_f != 0.0 else float(m.increment)
    if not 0.05 <= abs(inc_deg) <= 180.0:
        raise ScanError(where, f"increment: {inc_deg:g} deg is absurd (0.05 to 180)")
    n = min(OD_LEN, int(math.floor(360.0 / abs(inc_deg) + 1e-9)))
    raw = list(m.distances)
    if len(raw) != OD_LEN or any(d != UINT16_MAX for d in raw[n:]):
        raise ScanError(where, f"distances: values past the {n} sectors of {inc_deg:g} deg (wrong lengths)")
    lo_cm, hi_cm = int(m.min_distance), int(m.max_distance)
    if not 0 <= lo_cm < hi_cm < UINT16_MAX - 1:
        raise ScanError(where, f"range: min_distance {lo_cm} / max_distance {hi_cm} cm")
    dist: list[float | None] = []
    for d in raw[:n]:
        dist.append(None if d == UINT16_MAX else math.inf if d == hi_cm + 1 else d / 100.0)
    if all(d is None for d in dist):
        raise ScanError(where, "distances: every sector is UINT16_MAX (empty: no information at all)")
    angles = tuple(zero_rad - math.radians(off + j * inc_deg) for j in range(n))
    return RangeScan(
        source, m.time_usec * 1e-6, frame, angles, (math.radians(abs(inc_deg)),) * n, tuple(dist), lo_cm / 100.0,
        hi_cm / 100.0,
    )  # fmt: skip


@dataclass(frozen=True, slots=True)
class _Reading:
    orientation: int
    distance_m: float | None
    min_m: float
    max_m: float


@dataclass
class DistanceSensorGroups:
    """ArduPilot's 8 proximity sectors: the DISTANCE_SENSOR readings of one time_boot_ms grouped into one scan."""

    groups: dict[str, tuple[int, dict[int, _Reading]]] = field(default_factory=dict)

    def add(self, m: mavlink.MAVLink_message, source: str) -> list[ScanReceived | BadScan]:
        """The scans this reading completes: the previous group when a new time_boot_ms begins, this one when full."""
        out: list[ScanReceived | BadScan] = []
        o = int(m.orientation)
        if not 0 <= o < SECTOR_ORIENTATIONS:
            return out  # up, down or pitched: not a horizontal range (the caller counts it as ignored)
        lo, hi, d = int(m.min_distance), int(m.max_distance), int(m.current_distance)
        if not 0 <= lo < hi < UINT16_MAX:
            out.append(BadScan("DISTANCE_SENSOR", "range", f"min_distance {lo} / max_distance {hi} cm", source))
            return out
        reading = None if d == UINT16_MAX else (math.inf if d >= hi else d / 100.0)
        t = int(m.time_boot_ms)
        old = self.groups.get(source)
        if old is not None and (old[0] != t or o in old[1]):
            out.append(self._scan(source, *old))
            old = None
        readings = old[1] if old is not None else {}
        readings[o] = _Reading(o, reading, lo / 100.0, hi / 100.0)
        self.groups[source] = (t, readings)
        if len(readings) == SECTOR_ORIENTATIONS:
            del self.groups[source]
            out.append(self._scan(source, t, readings))
        return out

    @staticmethod
    def _scan(source: str, t_ms: int, readings: dict[int, _Reading]) -> ScanReceived | BadScan:
        """One scan of the sectors read: the greatest min and the least max of them (each reading kept sound)."""
        rs = [readings[k] for k in sorted(readings)]
        lo, hi = max(r.min_m for r in rs), min(r.max_m for r in rs)
        if hi <= lo:
            return BadScan(
                "DISTANCE_SENSOR", "range", f"the sectors' ranges do not overlap ({lo:g} / {hi:g} m)", source
            )
        angles = tuple(-math.radians(SECTOR_DEG * r.orientation) for r in rs)
        dist = tuple(r.distance_m for r in rs)
        width = (math.radians(SECTOR_DEG),) * len(rs)
        try:
            return ScanReceived(
                RangeScan(source, t_ms * 1e-3, ScanFrame.BODY, angles, width, dist, lo, hi), "DISTANCE_SENSOR"
            )
        except ScanError as e:
            return BadScan("DISTANCE_SENSOR", _kind(e), e.message, source)


@dataclass
class PointGroups:
    """OBSTACLE_DISTANCE_3D's points of one time_boot_ms, binned by direction into one points scan."""

    groups: dict[str, tuple[int, dict[int, float], float, float]] = field(default_factory=dict)

    def add(self, m: mavlink.MAVLink_message, source: str) -> list[ScanReceived | BadScan]:
        t = "OBSTACLE_DISTANCE_3D"
        if m.frame not in BODY_FRAMES:
            return [BadScan(t, "frame", f"frame: {m.frame} is not MAV_FRAME_BODY_FRD (12)", source)]
        x, y, lo, hi = float(m.x), float(m.y), float(m.min_distance), float(m.max_distance)
        if not all(math.isfinite(v) for v in (x, y, lo, hi, float(m.z))):
            return [BadScan(t, "nan", "x, y, z, min_distance or max_distance: NaN or infinite", source)]
        if not 0.0 <= lo < hi:
            return [BadScan(t, "range", f"min_distance {lo:g} / max_distance {hi:g} m", source)]
        out: list[ScanReceived | BadScan] = []
        ms = int(m.time_boot_ms)
        old = self.groups.get(source)
        if old is not None and old[0] != ms:
            out.append(self._scan(source, *old))
            old = None
        bins, glo, ghi = (old[1], max(old[2], lo), min(old[3], hi)) if old is not None else ({}, lo, hi)
        angle = math.atan2(-y, x)  # FRD's y is to the right: the core's counter-clockwise angle is atan2(-y, x)
        k = int(math.floor(math.degrees(angle) / POINT_BIN_DEG + 0.5)) % int(round(360.0 / POINT_BIN_DEG))
        d = math.hypot(x, y)
        bins[k] = min(bins.get(k, math.inf), d)
        self.groups[source] = (ms, bins, glo, ghi)
        return out

    @staticmethod
    def _scan(source: str, t_ms: int, bins: dict[int, float], lo: float, hi: float) -> ScanReceived | BadScan:
        if hi <= lo:
            return BadScan(
                "OBSTACLE_DISTANCE_3D", "range", f"the points' ranges do not overlap ({lo:g} / {hi:g})", source
            )
        keys = sorted(bins)
        angles = tuple(math.radians(k * POINT_BIN_DEG) for k in keys)
        widths = (math.radians(POINT_BIN_DEG),) * len(keys)
        dist = tuple(bins[k] for k in keys)
        try:
            scan = RangeScan(source, t_ms * 1e-3, ScanFrame.BODY, angles, widths, dist, lo, hi)
        except ScanError as e:
            return BadScan("OBSTACLE_DISTANCE_3D", _kind(e), e.message, source)
        return ScanReceived(scan, "OBSTACLE_DISTANCE_3D")


@dataclass
class RangeDecoder:
    """The range messages of the configured vehicle's system (any component) made scans; others dropped as BadScan."""

    vehicle_sysid: int
    distance_sensors: DistanceSensorGroups = field(default_factory=DistanceSensorGroups)
    points: PointGroups = field(default_factory=PointGroups)
    ignored: int = 0  # DISTANCE_SENSOR readings that are not horizontal (up, down)

    def decode(self, t: str, m: mavlink.MAVLink_message) -> list[ScanReceived | BadScan]:
        sysid, compid = m.get_srcSystem(), m.get_srcComponent()
        src = source_name(sysid, compid, t)
        if sysid != self.vehicle_sysid:
            return [BadScan(t, "system", f"from system {sysid}, not the vehicle's {self.vehicle_sysid}", src)]
        if t == "OBSTACLE_DISTANCE":
            try:
                return [ScanReceived(obstacle_distance_scan(m, src), t)]
            except ScanError as e:
                return [BadScan(t, _kind(e), e.message, src)]
        if t == "DISTANCE_SENSOR":
            if not 0 <= int(m.orientation) < SECTOR_ORIENTATIONS:
                self.ignored += 1
                return []
            return self.distance_sensors.add(m, src)
        return self.points.add(m, src)
