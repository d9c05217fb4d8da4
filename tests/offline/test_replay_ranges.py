"""Replay of a tlog with ArduPilot-style DISTANCE_SENSOR proximity (#13): the knowledge rebuilt with the decisions.

The log is written here: an armed ArduCopter flying north at 10 m/s (HEARTBEAT, LOCAL_POSITION_NED, ATTITUDE
from 1/1) and sim-bridge's lidar in its DISTANCE_SENSOR format (8 rays, component 158) seeing a wall to the
east. (The OBSTACLE_DISTANCE replay is tests/offline/test_ranges_flights.py's, on the tlog `avoidd --sim` records.)
"""

from __future__ import annotations

import io
import math

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.files.scenario import parse_scenario
from avoidd.files.tlog import TlogWriter
from avoidd.offline.replay import ReplayWorld, replay
from avoidd.vehicle import VehicleState
from sim_bridge.lidar import LidarPublisher, lidar_of

WALL = {
    "name": "wall_east",
    "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.5, "delay_s": 0.05, "step_s": 0.05},
    "sensing": {"model": "ranges", "range_m": 60.0, "noise_m": 0.0, "dropout": 0.0, "latency_s": 0.05},
    "start": [0.0, 0.0, 90.0],
    "target": [0.0, 400.0],
    "obstacles": [{"type": "polygon", "points": [[50, -40], [52, -40], [52, 200], [50, 200]]}],
}


def flight_tlog(seconds: float = 3.0) -> bytes:
    sc = parse_scenario(WALL)
    lidar = LidarPublisher(sc, lidar_of(sc, "distance_sensor"), "distance_sensor")
    buf = io.BytesIO()
    tlog = TlogWriter(buf)
    ap = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    t0 = 1_700_000_000.0
    armed = mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    for k in range(int(seconds * 50)):
        t = k * 0.02
        north = 10.0 * t
        if k % 50 == 0:
            hb = ap.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, armed, 4, 4)
            tlog.write(hb.pack(ap), t0 + t)
        ms = round(t * 1000)
        tlog.write(ap.attitude_encode(ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0).pack(ap), t0 + t)  # yaw 0: north
        tlog.write(ap.local_position_ned_encode(ms, north, 0.0, -20.0, 10.0, 0.0, 0.0).pack(ap), t0 + t)
        lidar.observe(t, VehicleState(0.0, north, math.pi / 2))
        for frame in lidar.poll(t):
            tlog.write(frame, t0 + t + 0.001)
    return buf.getvalue()


def test_a_proximity_log_replays_the_knowledge_with_the_decisions() -> None:
    sc = parse_scenario(WALL)
    world = ReplayWorld("wall_east", sc.limits, target=sc.target, sensed_only=True)
    res = replay(flight_tlog(), world)
    s = res.summary()["ranges"]
    assert res.ticks > 0 and s is not None
    assert s["applied"] >= 25 and set(s["bad"]) <= {"no_pose"} and s["range_m"] == 60.0, s
    feed = res.ranges.feed
    assert feed.mapping.sources["1:158 distance_sensor"].beam.value == "ray"  # the safe default for proximity
    g = feed.mapping.grid
    rows, cols = np.nonzero(g.known)
    xs = (g.i0 + cols + 0.5) * g.cell_m
    assert len(xs) > 0 and xs.min() > 45.0  # the east ray's returns: the wall, to the right of a vehicle going north
    known = res.ranges.geojson()
    assert known["features"][0]["properties"]["kind"] == "known_cells"
