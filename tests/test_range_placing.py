"""Placing a scan where the vehicle was (docs/range_sensing.md, section 4): arc interpolation of the pose history,
the sensor clock mapped onto the telemetry clock, late and early scans, unknown sources."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.geometry.obstacles import Polygon
from avoidd.mapping.range_mapping import PENDING_SCANS, RangeMapping
from avoidd.mapping.sensor import SensorModel
from avoidd.sensing import DENSE_LIDAR, ClockMap, Pose, PoseHistory, RangeScan, ScanFrame, SourceModel, interpolate
from avoidd.sensing.lidar import LidarModel, simulated_scan
from avoidd.sensing.source import Beam
from avoidd.vehicle import VehicleState, arc
from tests.common import COPTER


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-1.0, 1.0),  # omega
    st.floats(0.5, 30.0),  # speed
    st.floats(0.01, 0.5),  # sample period
    st.floats(0.0, 1.0),  # fraction
    st.floats(-math.pi, math.pi),
)
def test_arc_interpolation_is_exact_for_the_unicycle(omega, speed, dt, f, th0) -> None:  # type: ignore[no-untyped-def]
    a = VehicleState(3.0, -2.0, th0)
    b = arc(a, omega, dt, speed)
    mid = arc(a, omega, f * dt, speed)
    p = interpolate(Pose(0.0, *a), Pose(dt, *b), f * dt)
    assert math.hypot(p.x_m - mid.x_m, p.y_m - mid.y_m) <= 1e-9 * max(1.0, speed * dt)
    assert abs(math.remainder(p.heading_rad - mid.heading_rad, 2 * math.pi)) <= 1e-9


def test_history_keeps_its_horizon_and_refuses_outside_it() -> None:
    h = PoseHistory(horizon_s=1.0)
    for k in range(50):
        h = h.with_pose(Pose(0.1 * k, float(k), 0.0, 0.0))
    assert h.oldest_s <= 4.9 - 1.0 + 1e-9 and h.oldest_s > 4.9 - 1.2
    assert len(h.poses) <= 12
    assert h.at(h.oldest_s - 0.01) is None and h.at(5.0) is None
    p = h.at(4.85)
    assert p is not None and p.x_m == pytest.approx(48.5)
    assert h.with_pose(Pose(4.9, 0.0, 0.0, 0.0)) is h  # not newer: ignored


@settings(max_examples=40, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(0.0, 0.3), st.lists(st.floats(0.0, 0.2), min_size=1, max_size=30))
def test_the_clock_map_is_exact_for_a_constant_latency_and_late_by_at_most_the_jitter(offset, latency, jitter) -> None:  # type: ignore[no-untyped-def]
    """sensor time = local time + offset; each scan arrives latency + jitter_k after it was taken."""
    cm = ClockMap(min_latency_s=latency)
    for k, j in enumerate(jitter):
        t = 0.1 * k
        cm = cm.observe(t - offset, t + latency + j)
        err = cm.to_local(t - offset) - t
        assert -1e-6 <= err <= min(jitter[: k + 1]) + 1e-6


def _mapping(**kw: object) -> RangeMapping:
    return RangeMapping({"lidar": SourceModel(beam=Beam.SECTOR, min_latency_s=0.05)}, COPTER, 40.0, **kw)  # type: ignore[arg-type]


def _scan(t: float, d: float = 10.0, source: str = "lidar") -> RangeScan:
    inc = 2 * math.pi / 72
    return RangeScan(source, t, ScanFrame.BODY, tuple(inc * j for j in range(72)), (inc,) * 72, (d,) * 72, 0.2, 40.0)


def test_scans_are_counted_by_what_became_of_them() -> None:
    m = _mapping()
    for k in range(21):
        m.add_pose(Pose(0.1 * k, 1.5 * k, 0.0, 0.0))
    offset = 500.0  # the sensor's clock runs 500 s ahead
    assert m.add_scan(_scan(1.0 + offset), 1.05) == "applied"  # the first fixes the map: delay 0.05 - 500
    assert m.add_scan(_scan(1.9 + offset), 1.95) == "applied"
    assert m.add_scan(_scan(2.05 + offset), 2.10) == "pending"  # newer than the newest pose (2.0): waits
    assert m.add_scan(_scan(-5.0 + offset), 3.0) == "late"  # older than the history
    assert m.add_scan(_scan(1.0, source="camera"), 2.0) == "unknown_source"
    assert m.counts["applied"] == 2 and m.counts["late"] == 1 and m.counts["unknown_source"] == 1
    m.add_pose(Pose(2.1, 31.5, 0.0, 0.0))
    assert m.counts["applied"] == 3 and not m.pending
    for k in range(PENDING_SCANS + 3):
        m.add_scan(_scan(3.0 + 0.01 * k + offset), 3.1)
    assert len(m.pending) == PENDING_SCANS and m.counts["pending_dropped"] == 3


def test_an_unknown_source_is_taken_with_the_default_when_one_is_configured() -> None:
    m = RangeMapping({}, COPTER, 40.0, default_source=SourceModel())
    m.add_pose(Pose(0.0, 0.0, 0.0, 0.0))
    assert m.add_scan(_scan(0.0, source="mystery"), 0.0) == "applied"
    assert m.grid is not None and not m.grid.seen_free.any()  # the default (a ray of no width) asserts no free space
    assert m.grid.known.any()


def _fly_past_a_box(latency_s: float, min_latency_s: float, time_error_s: float = 0.0) -> tuple[int, RangeMapping]:
    """East at 15 m/s past a box 5 m north of the path; every scan taken latency_s (plus 0 or 1 tick) before it
    reaches the mapping, stamped on a clock 1234.5 s behind. How many seen-free cells meet the box."""
    box = Polygon(((20.0, 5.0), (30.0, 5.0), (30.0, 15.0), (20.0, 15.0)))
    model = SensorModel((box,), 41.0)
    lidar = LidarModel(range_m=40.0, noise_m=0.0, dropout=0.0, latency_s=latency_s, clock_offset_s=-1234.5)
    src = SourceModel(beam=Beam.SECTOR, min_latency_s=min_latency_s, time_error_s=time_error_s)
    m = RangeMapping({"lidar": src}, COPTER, 40.0)
    truth = PoseHistory(5.0)
    rng = np.random.default_rng(1)
    for k in range(200):
        t = 0.02 * k
        p = Pose(t, 15.0 * t, 0.0, 0.0)
        truth = truth.with_pose(p)
        m.add_pose(p)
        if k % 5 == 0:
            taken = t - latency_s - 0.02 * int(rng.integers(0, 2))
            pose = truth.at(taken)
            if pose is not None:
                assert m.add_scan(simulated_scan(model, lidar, pose, k), taken + latency_s) == "applied"
    g = m.grid
    assert g is not None
    c = g.cell_m
    rows, cols = np.nonzero(g.seen_free)
    x0, y0 = (cols + g.i0) * c, (rows + g.j0) * c
    bx0, by0, bx1, by1 = box.bounds
    assert g.known[math.floor(10.0 / c) - g.j0, math.floor(25.0 / c) - g.i0]  # the box's middle: in its own shadow
    return int(((x0 < bx1) & (x0 + c > bx0) & (y0 < by1) & (y0 + c > by0)).sum()), m


@pytest.mark.parametrize("latency_s", [0.05, 0.3])
def test_a_scan_is_placed_where_the_vehicle_was_despite_clock_offset_and_latency(latency_s: float) -> None:
    """With the least latency configured, the clock map places each scan where it was taken: nothing false."""
    assert _fly_past_a_box(latency_s, latency_s)[0] == 0


def test_a_misplaced_scan_would_assert_free_space_on_the_obstacle() -> None:
    """The same flight with the latency left out of the clock map: scans placed 4.5 m late, free space on the box;
    with that error declared as the source's time error (cells tested grown by U dt), nothing false again."""
    assert _fly_past_a_box(0.3, 0.0)[0] > 0
    assert _fly_past_a_box(0.3, 0.0, time_error_s=0.3)[0] == 0


def test_out_of_order_scans_assert_nothing_false() -> None:
    box = Polygon(((8.0, -3.0), (11.0, -3.0), (11.0, 3.0), (8.0, 3.0)))
    model = SensorModel((box,), 41.0)
    lidar = LidarModel(range_m=40.0, noise_m=0.1, dropout=0.1, latency_s=0.0, clock_offset_s=0.0)
    # Stamped on the telemetry clock (as ArduPilot's proximity is): arrivals in any order, each placed exactly.
    src = SourceModel(beam=Beam.SECTOR, range_error_m=0.1, telemetry_clock=True)
    m = RangeMapping({"lidar": src}, COPTER, 40.0, horizon_s=10.0)
    poses = [Pose(0.1 * k, -20.0 + 1.5 * k, 0.5 * math.sin(k), 0.2 * math.cos(k)) for k in range(12)]
    for p in poses:
        m.add_pose(p)
    scans = [simulated_scan(model, lidar, p, k) for k, p in enumerate(poses)]
    for k in (5, 1, 9, 0, 11, 3):
        assert m.add_scan(scans[k], poses[-1].t_s) == "applied"
    g = m.grid
    assert g is not None
    rows, cols = np.nonzero(g.seen_free)
    c = g.cell_m
    x0, y0 = (cols + g.i0) * c, (rows + g.j0) * c
    assert not ((x0 < 11.0) & (x0 + c > 8.0) & (y0 < 3.0) & (y0 + c > -3.0)).any()
    assert g.known[math.floor(0.0 / c) - g.j0, math.floor(8.5 / c) - g.i0]


def test_the_window_follows_the_vehicle_and_forgets_far_cells() -> None:
    m = RangeMapping({"lidar": DENSE_LIDAR}, COPTER, 40.0)
    m.add_pose(Pose(0.0, 0.0, 0.0, 0.0))
    m.add_scan(_scan(0.0, d=10.0), 0.0)
    g0 = m.grid
    assert g0 is not None and g0.known.any()
    size = g0.size
    for k in range(1, 400):  # fly 600 m east
        m.add_pose(Pose(0.1 * k, 1.5 * k, 0.0, 0.0))
        if k % 10 == 0:
            m.add_scan(_scan(0.1 * k, d=math.inf), 0.1 * k)
    g = m.grid
    assert g is not None and g.size == size  # the same memory
    assert g.i0 > g0.i0 + size  # moved on
    assert not g.known.any()  # the first scan's shadows (near x = 0) are forgotten, none sensed since
