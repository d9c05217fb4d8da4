"""`sim-bridge --lidar`: the scenario's obstacles ray-cast by the simulated lidar and published over MAVLink.

The scan is `avoidd.sensing.lidar.simulated_scan` (the headless simulator's, so both fly the same sensor),
taken every 1 / rate_hz seconds from where the vehicle really was then (the emulator's own pose,
interpolated), with the scenario's `sensing` block's sectors, range, noise, dropout and latency: the
scan taken at t is sent at t + latency_s, stamped t on the vehicle's boot clock (the clock of the
telemetry's time_boot_ms).

It is sent from its own component, `LIDAR_COMPONENT` = 158 (MAV_COMP_ID_PERIPHERAL: "a generic autopilot
peripheral ... that does not implement the parameter microservice", which a lidar driver is; 195,
MAV_COMP_ID_PATHPLANNER, would claim a planner), of the vehicle's system, as a driver on the companion or
the autopilot's serial port does. Two formats:

* `obstacle_distance` (the default): OBSTACLE_DISTANCE, MAV_FRAME_BODY_FRD, element j at j * 360 / n
  degrees clockwise from the nose (the core's sector (n - j) mod n), `increment` and `increment_f` both
  set, distances in cm rounded (so the range error to configure is noise_m + 0.005 m), UINT16_MAX for a
  dropout, max_distance + 1 for nothing within range. At most 72 sectors (the message's).
* `distance_sensor`: ArduPilot's proximity as its SITL publishes it: 8 DISTANCE_SENSOR, one per
  orientation MAV_SENSOR_ROTATION_NONE .. YAW_315 (id 10 + k), one ray along each sector's centre line, all
  with the scan's time_boot_ms; a dropout is not sent (ArduPilot sends valid sectors only), nothing within
  range is sent as max_distance.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.errors import InputError
from avoidd.files.scenario import Scenario
from avoidd.mapping.sensor import SensorModel
from avoidd.sensing.lidar import LidarModel, simulated_scan
from avoidd.sensing.pose import Pose, PoseHistory
from avoidd.sensing.scan import MAVLINK_MAX_RANGE_M, RangeScan
from avoidd.sensing.source import Beam
from avoidd.vehicle import VehicleState

LIDAR_COMPONENT = mavlink.MAV_COMP_ID_PERIPHERAL  # 158
FORMATS = ("obstacle_distance", "distance_sensor")
UINT16_MAX = 65535
DS_FIRST_ID = 10  # ArduPilot's proximity sectors: DISTANCE_SENSOR id 10 .. 17


class _Outbox:
    def __init__(self) -> None:
        self.frames: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.frames.append(bytes(data))


def lidar_of(scenario: Scenario, fmt: str) -> LidarModel:
    """The scenario's simulated lidar (its sensing block; a default 72-sector 10 Hz lidar of its range otherwise)."""
    if fmt not in FORMATS:
        raise InputError("--lidar-format", f"must be one of {', '.join(FORMATS)}, got {fmt!r}")
    s = scenario.sensing
    if s is None:
        raise InputError("--lidar", f"{scenario.source}: has no sensing block (sensing: {{model: ranges, range_m: R}})")
    base = s.lidar() if s.model == "ranges" else LidarModel(range_m=s.range_m)
    if fmt == "distance_sensor":
        return replace(base, sectors=8, beam=Beam.RAY, clock_offset_s=0.0)
    if base.sectors > 72:
        raise InputError("--lidar", f"sensing.sectors: OBSTACLE_DISTANCE carries at most 72, got {base.sectors}")
    if base.range_m > MAVLINK_MAX_RANGE_M:  # max_distance and max_distance + 1 ("nothing within range") are uint16 cm
        raise InputError(
            "--lidar",
            f"{scenario.source}: sensing.range_m: {base.range_m:g} m is beyond what OBSTACLE_DISTANCE and "
            f"DISTANCE_SENSOR carry (centimetres in 16 bits: at most {MAVLINK_MAX_RANGE_M:g} m)",
        )
    return replace(base, clock_offset_s=0.0)


class LidarPublisher:
    """The lidar's frames, due at each scan's time plus its latency (`poll`), from its own component."""

    def __init__(self, scenario: Scenario, lidar: LidarModel, fmt: str = "obstacle_distance", system_id: int = 1):
        self.lidar, self.fmt = lidar, fmt
        self._out = _Outbox()
        self._mav = mavlink.MAVLink(self._out, srcSystem=system_id, srcComponent=LIDAR_COMPONENT)
        self.sensor = SensorModel(tuple(scenario.obstacles), lidar.range_m + lidar.noise_m + 1.0)
        self.history = PoseHistory(max(2.0, 4.0 * (lidar.period_s + lidar.latency_s)))
        self.index = 0
        self.sent = 0
        self.in_flight: deque[tuple[float, RangeScan]] = deque()

    def observe(self, now_s: float, pose: VehicleState) -> None:
        """The vehicle's true pose at now_s; the scans due by now are taken (from where it was at their time)."""
        self.history = self.history.with_pose(Pose(now_s, pose.x_m, pose.y_m, pose.heading_rad))
        period = self.lidar.period_s
        while self.index * period <= now_s + 1e-9:
            when = self.index * period
            p = self.history.at(when) or self.history.poses[-1]._replace(t_s=when)  # before the first pose: the start
            self.in_flight.append((when + self.lidar.latency_s, simulated_scan(self.sensor, self.lidar, p, self.index)))
            self.index += 1

    def next_due_s(self) -> float:
        if self.in_flight:
            return self.in_flight[0][0]
        return self.index * self.lidar.period_s

    def poll(self, now_s: float) -> list[bytes]:
        """The frames of the scans whose latency has passed."""
        while self.in_flight and self.in_flight[0][0] <= now_s + 1e-9:
            _, scan = self.in_flight.popleft()
            self._send(scan)
        frames, self._out.frames = self._out.frames, []
        self.sent += len(frames)
        return frames

    def _send(self, scan: RangeScan) -> None:
        lo_cm, hi_cm = round(scan.min_range_m * 100.0), round(scan.max_range_m * 100.0)
        n = len(scan.distances_m)

        def cm(d: float | None, clear: int) -> int:
            if d is None:
                return UINT16_MAX
            if d == float("inf"):
                return clear
            return min(max(round(d * 100.0), 0), hi_cm)

        if self.fmt == "obstacle_distance":
            # element j clockwise at j * inc from the nose = the core's (counter-clockwise) sector (n - j) mod n
            dist = [cm(scan.distances_m[(n - j) % n], hi_cm + 1) for j in range(n)] + [UINT16_MAX] * (72 - n)
            inc = 360.0 / n
            self._mav.send(
                self._mav.obstacle_distance_encode(
                    round(scan.time_s * 1e6),
                    mavlink.MAV_DISTANCE_SENSOR_LASER,
                    dist,
                    round(inc),
                    lo_cm,
                    hi_cm,
                    inc,
                    0.0,
                    mavlink.MAV_FRAME_BODY_FRD,
                )  # fmt: skip
            )
            return
        t_ms = round(scan.time_s * 1000.0)
        for k in range(8):  # orientation k: 45 k degrees clockwise = the core's ray (8 - k) mod 8
            d = scan.distances_m[(8 - k) % 8]
            if d is None:
                continue
            self._mav.send(
                self._mav.distance_sensor_encode(
                    t_ms, lo_cm, hi_cm, cm(d, hi_cm), mavlink.MAV_DISTANCE_SENSOR_LASER, DS_FIRST_ID + k, k, 0
                )
            )
