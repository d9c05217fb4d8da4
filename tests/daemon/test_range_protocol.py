"""Range messages at the MAVLink boundary (#13): real pymavlink-encoded OBSTACLE_DISTANCE and DISTANCE_SENSOR frames
through `Connection.receive_data`, their exact semantics in the core's frame, and bad scans dropped and counted."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.config.ranges import RangeSensingConfig
from avoidd.daemon.protocol import Attitude, BadScan, Connection, Position, ScanReceived
from avoidd.daemon.range_feed import RangeFeed
from avoidd.sensing.scan import ScanFrame
from avoidd.vehicle import VehicleLimits

U16 = 65535
BODY, NED = mavlink.MAV_FRAME_BODY_FRD, mavlink.MAV_FRAME_LOCAL_NED


def od_frame(
    distances: list[int], *, sysid: int = 1, compid: int = 158, increment: int = 5, increment_f: float = 0.0,
    offset: float = 0.0, frame: int = BODY, lo: int = 20, hi: int = 4000, t_us: int = 1_500_000,
) -> bytes:  # fmt: skip
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    d = distances + [U16] * (72 - len(distances))
    return mav.obstacle_distance_encode(t_us, 0, d, increment, lo, hi, increment_f, offset, frame).pack(mav)


def ds_frame(orientation: int, cm: int, *, t_ms: int = 2000, compid: int = 1, lo: int = 20, hi: int = 3000) -> bytes:
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=compid)
    return mav.distance_sensor_encode(t_ms, lo, hi, cm, 0, 10 + orientation, orientation, 0).pack(mav)


def received(*frames: bytes) -> list[object]:
    conn = Connection(autopilot_sysid=1, autopilot_compid=1)
    return [ev for f in frames for ev in conn.receive_data(f)]


def test_obstacle_distance_semantics_in_the_core_frame() -> None:
    # 72 sectors of 5 deg from the nose, clockwise: a return at 12.34 m, no information, nothing within range
    (ev,) = received(od_frame([1234, U16, 4001] + [4001] * 69))
    assert isinstance(ev, ScanReceived) and ev.message == "OBSTACLE_DISTANCE"
    s = ev.scan
    assert s.source == "1:158 obstacle_distance" and s.frame is ScanFrame.BODY and s.time_s == 1.5
    assert s.distances_m[:3] == (12.34, None, math.inf) and len(s.distances_m) == 72
    assert s.angles_rad[1] == pytest.approx(-math.radians(5.0))  # 5 deg clockwise = -5 deg counter-clockwise
    assert s.widths_rad[0] == pytest.approx(math.radians(5.0))
    assert (s.min_range_m, s.max_range_m) == (0.2, 40.0)
    assert s.readings()[:3] == ("return", "none", "clear")


def test_increment_f_wins_and_north_frames_turn_to_east() -> None:
    # increment_f 10 deg over increment 5: 36 sectors; LOCAL_NED: element 0 at north + offset 90 (east) = 0 rad
    (ev,) = received(od_frame([500] * 36, increment=5, increment_f=10.0, offset=90.0, frame=NED))
    assert isinstance(ev, ScanReceived)
    s = ev.scan
    assert len(s.distances_m) == 36 and s.frame is ScanFrame.WORLD
    assert s.angles_rad[0] == pytest.approx(0.0) and s.angles_rad[9] == pytest.approx(-math.pi / 2)  # south


def test_a_reading_below_min_distance_is_ignored() -> None:
    (ev,) = received(od_frame([10, 500] + [4001] * 70))
    assert isinstance(ev, ScanReceived) and ev.scan.readings()[:2] == ("none", "return")


@pytest.mark.parametrize(
    ("frame", "kind"),
    [
        (od_frame([500] * 72, frame=mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT), "frame"),
        (od_frame([500] * 72, increment=0), "increment"),
        (od_frame([500] * 72, increment=10), "wrong_length"),  # 36 sectors of 10 deg, then values past them
        (od_frame([500] * 72, increment_f=float("nan")), "nan"),
        (od_frame([500] * 72, sysid=7), "system"),
        (od_frame([U16] * 72), "empty"),  # no sector has information
        (od_frame([500] * 72, lo=500, hi=400), "range"),
    ],
)
def test_bad_obstacle_distance_is_a_bad_scan(frame: bytes, kind: str) -> None:
    (ev,) = received(frame)
    assert isinstance(ev, BadScan) and ev.kind == kind and "\n" not in ev.reason


def test_distance_sensor_sectors_of_one_time_are_one_scan() -> None:
    frames = [ds_frame(k, 500 + 100 * k) for k in range(8)]
    evs = received(ds_frame(mavlink.MAV_SENSOR_ROTATION_PITCH_90, 800), *frames)  # id 19, up: ignored
    (ev,) = evs
    assert isinstance(ev, ScanReceived) and ev.message == "DISTANCE_SENSOR"
    s = ev.scan
    assert s.source == "1:1 distance_sensor" and s.time_s == 2.0 and len(s.distances_m) == 8
    assert s.distances_m[2] == 7.0 and s.angles_rad[2] == pytest.approx(-math.pi / 2)  # YAW_90: to the right
    assert s.widths_rad[0] == pytest.approx(math.pi / 4)


def test_a_partial_distance_sensor_group_goes_when_the_next_time_begins() -> None:
    evs = received(ds_frame(0, 3000), ds_frame(4, 700), ds_frame(0, 900, t_ms=2100))
    (ev,) = evs
    assert isinstance(ev, ScanReceived)
    assert ev.scan.distances_m == (math.inf, 7.0)  # at max_distance: nothing within range


def feed() -> RangeFeed:
    f = RangeFeed(RangeSensingConfig(range_m=40.0), position_source="local")
    f.start(VehicleLimits(10.0, 0.5, 0.05, 0.02, 1.5))
    return f


def test_bad_scans_are_counted_logged_once_per_kind_and_assert_nothing(caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.WARNING, logger="avoidd.ranges")
    f = feed()
    f.on_event(Attitude(0.0, 0.0, 0.0, 0.0, 1000), 0.0)
    f.on_event(Position(0.0, 0.0, 0.0, 0.0, 1000, "local"), 0.0)
    for ev in received(*[od_frame([500] * 72, increment=0)] * 3, *[od_frame([500] * 72, sysid=9)] * 2):
        f.on_event(ev, 0.01)
    f.drain()
    assert f.bad == {"increment": 3, "system": 2} and f.applied == 0
    assert f.mapping is not None and f.mapping.grid is not None and f.mapping.grid.known_count() == 0
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 2 and all("further ones counted" in line for line in lines)


def test_a_scan_is_applied_on_the_boot_clock_and_counted() -> None:
    f = feed()
    f.on_event(Attitude(math.pi / 2, 0.0, 0.0, 0.0, 1000), 5.0)
    f.on_event(Position(0.0, 0.0, 0.0, 10.0, 1000, "local"), 5.0)
    f.on_event(Position(0.0, 1.0, 0.0, 10.0, 1100, "local"), 5.1)
    (ev,) = received(od_frame([1000] * 72, t_us=1_050_000, lo=20, hi=4000))
    f.on_event(ev, 5.12)  # at 1.12 s on the boot clock (a source with no latency configured: placed on arrival)
    f.drain()
    assert f.applied == 0  # newer than the newest pose: it waits for the next one
    f.on_event(Position(0.0, 2.0, 0.0, 10.0, 1200, "local"), 5.2)
    world = f.drain()
    assert f.applied == 1 and world is not None and f.summary()["poses"] == 3


def od3d_frame(x: float, y: float, *, t_ms: int = 3000, frame: int = BODY, z: float = 0.0) -> bytes:
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=197)
    return mav.obstacle_distance_3d_encode(t_ms, 0, frame, 65535, x, y, z, 0.2, 30.0).pack(mav)


def test_obstacle_points_of_one_time_are_one_points_scan_that_asserts_no_free_space() -> None:
    evs = received(od3d_frame(10.0, 0.0), od3d_frame(10.0, 0.05), od3d_frame(0.0, 5.0), od3d_frame(1.0, 1.0, t_ms=3100))
    (ev,) = evs  # the group of 3000 ms, handed over when 3100 ms began
    assert isinstance(ev, ScanReceived) and ev.message == "OBSTACLE_DISTANCE_3D"
    s = ev.scan
    # two points within one 1-degree bin: its least distance; (0, 5) in FRD is 5 m to the right: -90 deg
    assert len(s.distances_m) == 2 and min(s.distances_m) == pytest.approx(5.0)
    assert sorted(round(math.degrees(a)) % 360 for a in s.angles_rad) == [0, 270]
    f = feed()
    f.on_event(Attitude(0.0, 0.0, 0.0, 0.0, 3000), 0.0)
    f.on_event(Position(0.0, 0.0, 0.0, 0.0, 3000, "local"), 0.0)
    f.on_event(Position(0.0, 0.0, 0.0, 0.0, 3200, "local"), 0.2)
    f.on_event(ev, 0.1)
    f.drain()
    m = f.mapping
    assert f.applied == 1 and m is not None and m.sources[s.source].beam.value == "points"
    assert m.grid is not None and m.grid.known_count() > 0 and not m.grid.seen_free.any()  # points: no free space


@pytest.mark.parametrize(
    ("frame", "kind"),
    [(od3d_frame(1.0, 0.0, frame=NED), "frame"), (od3d_frame(float("nan"), 0.0), "nan")],
)
def test_bad_obstacle_points_are_bad_scans(frame: bytes, kind: str) -> None:
    (ev,) = received(frame)
    assert isinstance(ev, BadScan) and ev.kind == kind


@settings(max_examples=150, deadline=None)
@given(
    distances=st.lists(st.integers(0, U16), min_size=72, max_size=72),
    increment=st.integers(0, 255),
    increment_f=st.floats(allow_nan=True, allow_infinity=True, width=32),
    offset=st.floats(allow_nan=True, allow_infinity=True, width=32),
    frame=st.integers(0, 25),
    lo=st.integers(0, U16),
    hi=st.integers(0, U16),
)
def test_any_obstacle_distance_is_a_scan_or_a_bad_scan_never_a_crash(  # type: ignore[no-untyped-def]
    distances, increment, increment_f, offset, frame, lo, hi
) -> None:
    conn = Connection(autopilot_sysid=1, autopilot_compid=1)
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=158)
    msg = mav.obstacle_distance_encode(0, 0, distances, increment, lo, hi, increment_f, offset, frame)
    evs = conn.receive_data(msg.pack(mav))
    assert len(evs) == 1 and isinstance(evs[0], (ScanReceived, BadScan))
    if isinstance(evs[0], ScanReceived):  # what is asserted is what the message said, nothing more
        s = evs[0].scan
        n = len(s.distances_m)
        assert s.distances_m == tuple(
            None if d == U16 else math.inf if d == hi + 1 else d / 100.0 for d in distances[:n]
        )


def test_a_lidar_mounted_to_the_right_sees_to_the_right() -> None:
    """yaw_offset_deg is clockwise (MAVLink's sense): a return ahead of a sensor turned 90 deg lands to the right."""
    from pathlib import Path

    from avoidd.daemon.config import Reader
    from avoidd.daemon.config.ranges import ranges_section

    doc = {"sensing": "mavlink", "range_m": 40, "sources": {"side": {"component": 158, "beam": "sector",
           "yaw_offset_deg": 90}}}  # fmt: skip
    f = RangeFeed(ranges_section(Reader("a.yaml", Path(".")), doc), position_source="local")
    f.start(VehicleLimits(10.0, 0.5, 0.05, 0.02, 1.5))
    for t_ms in (1000, 1100, 1200):  # heading north (MAVLink yaw 0 = the core's pi / 2)
        f.on_event(Attitude(math.pi / 2, 0.0, 0.0, 0.0, t_ms), t_ms / 1000)
        f.on_event(Position(0.0, 0.0, 0.0, 0.0, t_ms, "local"), t_ms / 1000)
    (ev,) = received(od_frame([1000] + [U16] * 71, t_us=1_100_000))  # one sector, the sensor's own forward
    f.on_event(ev, 1.15)
    f.drain()
    g = f.mapping.grid  # type: ignore[union-attr]
    rows, cols = np.nonzero(g.known)
    xs, ys = (g.i0 + cols + 0.5) * g.cell_m, (g.j0 + rows + 0.5) * g.cell_m
    assert f.applied == 1 and len(xs) > 0
    assert xs.min() > 9.0 and abs(float(np.mean(ys))) < 2.0  # east of a vehicle heading north: to its right
