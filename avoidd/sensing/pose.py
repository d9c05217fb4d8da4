"""Where the vehicle was when a scan was taken: the pose history, its interpolation, the sensor clock's map.

Docs/range_sensing.md, section 4. `PoseHistory` keeps the poses of the last
`horizon_s` seconds on the telemetry clock and interpolates between the two
that bracket a time along the circular arc joining them (exact for the
unicycle of eq. 3.22 under a command held between the samples). `ClockMap`
maps a sensor's clock onto the telemetry clock by the minimum-delay filter.
Both are immutable: each new sample gives a new value.

>>> h = PoseHistory(horizon_s=1.0).with_pose(Pose(0.0, 0.0, 0.0, 0.0)).with_pose(Pose(1.0, 10.0, 0.0, 0.0))
>>> h.at(0.25)
Pose(t_s=0.25, x_m=2.5, y_m=0.0, heading_rad=0.0)
>>> round(ClockMap().observe(100.0, 3.05).observe(100.1, 3.17).to_local(100.1), 9)
3.15
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from avoidd.vehicle import wrap_angle

CLOCK_WINDOW = 64  # scans over which ClockMap takes its least delay
TIME_SLACK_S = 1e-9  # times this close to the history's ends are at its ends (the clock map's rounding)


class Pose(NamedTuple):
    """The vehicle at t_s on the telemetry clock: position (x east, y north) and heading (CCW from east)."""

    t_s: float
    x_m: float
    y_m: float
    heading_rad: float


def interpolate(a: Pose, b: Pose, t_s: float) -> Pose:
    """The pose at t_s between a and b along the circular arc through both (a straight line when dtheta = 0).

    On an arc turning by dtheta, the chord to the point at fraction f turns
    by -(1 - f) dtheta / 2 from the whole chord and has length
    |b - a| sin(f dtheta / 2) / sin(dtheta / 2). Using the measured chord
    (not the headings' directions) keeps a crabbing vehicle's positions on
    its track.
    """
    span = b.t_s - a.t_s
    f = 0.0 if span <= 0.0 else min(max((t_s - a.t_s) / span, 0.0), 1.0)
    dth = wrap_angle(b.heading_rad - a.heading_rad)
    dx, dy = b.x_m - a.x_m, b.y_m - a.y_m
    half = 0.5 * dth
    if abs(half) < 1e-9:
        scale, turn = f, 0.0
    else:
        scale, turn = math.sin(f * half) / math.sin(half), -(1.0 - f) * half
    c, s = math.cos(turn), math.sin(turn)
    return Pose(
        t_s, a.x_m + scale * (c * dx - s * dy), a.y_m + scale * (s * dx + c * dy), wrap_angle(a.heading_rad + f * dth)
    )


@dataclass(frozen=True)
class PoseHistory:
    """The poses of the last horizon_s seconds (telemetry clock), oldest first."""

    horizon_s: float = 2.0
    poses: tuple[Pose, ...] = ()

    def with_pose(self, p: Pose) -> PoseHistory:
        """The history with p appended (a pose not newer than the newest is ignored) and old ones dropped."""
        if self.poses and p.t_s <= self.poses[-1].t_s:
            return self
        keep = self.poses
        cut = p.t_s - self.horizon_s
        k = 0
        while k < len(keep) - 1 and keep[k + 1].t_s <= cut:
            k += 1
        return PoseHistory(self.horizon_s, keep[k:] + (p,))

    @property
    def newest_s(self) -> float:
        return self.poses[-1].t_s if self.poses else -math.inf

    @property
    def oldest_s(self) -> float:
        return self.poses[0].t_s if self.poses else math.inf

    def at(self, t_s: float) -> Pose | None:
        """The interpolated pose at t_s, or None when t_s is outside the history (by more than TIME_SLACK_S)."""
        ps = self.poses
        if not ps or t_s < ps[0].t_s - TIME_SLACK_S or t_s > ps[-1].t_s + TIME_SLACK_S:
            return None
        t_s = min(max(t_s, ps[0].t_s), ps[-1].t_s)
        lo, hi = 0, len(ps) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if ps[mid].t_s <= t_s:
                lo = mid
            else:
                hi = mid
        if lo == hi:
            return ps[lo]._replace(t_s=t_s)
        return interpolate(ps[lo], ps[hi], t_s)


@dataclass(frozen=True)
class ClockMap:
    """sensor time -> local time: t + min over the last CLOCK_WINDOW scans of (arrival - sensor time) - min_latency_s.

    With a constant latency equal to min_latency_s the map is exact; any
    larger least latency places scans late by the excess, which the source's
    time_error_s must bound (docs/range_sensing.md, section 4). A sensor on
    the telemetry clock itself needs no map (`identity`).
    """

    min_latency_s: float = 0.0
    delays: tuple[float, ...] = ()
    identity: bool = False

    def observe(self, sensor_s: float, arrival_s: float) -> ClockMap:
        """The map after a scan stamped sensor_s arrived at local time arrival_s."""
        if self.identity:
            return self
        return ClockMap(self.min_latency_s, (self.delays + (arrival_s - sensor_s,))[-CLOCK_WINDOW:], False)

    @property
    def ready(self) -> bool:
        return self.identity or bool(self.delays)

    def to_local(self, sensor_s: float) -> float:
        """The sensor time on the local clock (the sensor time itself before any scan was observed)."""
        if self.identity or not self.delays:
            return sensor_s
        return sensor_s + min(self.delays) - self.min_latency_s
