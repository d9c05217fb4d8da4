"""The emulator in wind: the air mass the headless plant flies, the airframe drifting in it exactly, and WIND /
WIND_COV reported as each autopilot reports them, at the rate asked for."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol import Connection, WindEstimate
from avoidd.errors import InputError
from avoidd.files.scenario import load_scenario, parse_scenario
from avoidd.frames import GeoOrigin
from avoidd.offline.wind_plant import WindPlant
from avoidd.wind import ground_speed_on_course, predict_in_air_mass
from sim_bridge.modes import Autopilot, Flavour, Mode, VehicleType
from sim_bridge.simulated_vehicle import SimulatedVehicle
from sim_bridge.vehicle_link import LinkConfig, VehicleLink
from sim_bridge.wind import air_mass
from tests.common import ROOT

EXAMPLE = ROOT / "examples" / "wind_02_polygon.yaml"
PLANE = Flavour(Autopilot.ARDUPILOT, VehicleType.PLANE)
PX4_PLANE = Flavour(Autopilot.PX4, VehicleType.PLANE)
STEADY = {
    "vehicle": {"speed_m_s": 20.0, "max_turn_rate_rad_s": 0.3, "delay_s": 0.0, "step_s": 0.02},
    "wind": {"speed_m_s": 8.0, "from_deg": 300.0},
    "start": [0.0, 0.0, 0.5],
    "target": [5000.0, 0.0],
}


def test_the_air_mass_is_the_headless_plants_and_its_drift_is_exact() -> None:
    sc = load_scenario(EXAMPLE)
    air = air_mass(sc)
    assert air is not None
    wl = sc.wind_limits
    assert wl is not None
    plant = WindPlant(sc.start, wl, sc.wind_seed, round(sc.max_time_s / sc.limits.step_s))  # as `simulate` flies
    for k in range(0, 2000, 7):  # the same steady wind and the same gusts, step for step
        plant.k = k
        assert air.at(k * 0.02 + 0.005) == pytest.approx(plant.wind_at(k * 0.02 + 0.005), abs=1e-12)
    ts = np.linspace(1.013, 7.391, 20001)
    w = np.array([air.at(t) for t in ts])
    numeric = np.trapezoid(w, ts, axis=0)  # fine trapezoids of the piecewise linear W
    assert air.drift(1.013, 7.391) == pytest.approx(tuple(numeric), abs=1e-6)
    g = np.array([air.at(t) for t in np.arange(0.0, 60.0, 0.01)]) - np.array(air.steady)
    assert np.hypot(g[:, 0], g[:, 1]).max() <= sc.wind.gust_m_s + 1e-12  # type: ignore[union-attr]


@pytest.mark.parametrize("omega", [0.0, 0.2, -0.3])
def test_the_ideal_plane_flies_the_arc_in_the_air_mass_plus_the_drift(omega: float) -> None:
    """Heading-rate commands in a steady wind: eq. 3.22's arc through the air, plus W t (predict_in_air_mass)."""
    sc = parse_scenario(STEADY)
    v = SimulatedVehicle(sc, PLANE, delay_s=0.0)
    start = v.kinematics.pose  # the nose: the start's angle is the course
    wx, wy = sc.wind.steady_m_s  # type: ignore[union-attr]
    vx, vy = v.kinematics.v_east_m_s, v.kinematics.v_north_m_s
    assert math.atan2(vy, vx) == pytest.approx(0.5) and start.heading_rad != pytest.approx(0.5)
    for k in range(20):  # a setpoint every 0.5 s (GUID_TIMEOUT would level the wings)
        v.advance_to(0.5 * k)
        v.command_turn_rate(0.5 * k, omega)
    v.advance_to(10.0)
    want = predict_in_air_mass(start, omega, (), 0.0, 10.0, 20.0, wx, wy)
    got = v.kinematics.pose
    assert (got.x_m, got.y_m) == pytest.approx((want.x_m, want.y_m), abs=1e-5)
    row = v.trajectory[-1]
    assert (row.wind_east_m_s, row.wind_north_m_s) == pytest.approx((wx, wy))
    assert row.course_rad == pytest.approx(
        math.atan2(20 * math.sin(row.heading_rad) + wy, 20 * math.cos(row.heading_rad) + wx)
    )


def test_a_vehicle_at_rest_does_not_drift() -> None:
    """A copter waiting in HOLD at its start (as `avoidd --sim` starts one) holds its place; its flight, and the
    wind's clock, begin when it enters GUIDED."""
    sc = parse_scenario(STEADY)
    v = SimulatedVehicle(sc, Flavour(Autopilot.ARDUPILOT, VehicleType.COPTER), mode=Mode.HOLD)
    v.advance_to(5.0)
    assert (v.kinematics.pose.x_m, v.kinematics.pose.y_m) == (0.0, 0.0) and v.kinematics.speed_m_s == 0.0
    v.request_mode(5.0, Mode.GUIDED)
    v.advance_to(6.0)
    assert v.trajectory[0].time_s == 5.0 and v.kinematics.speed_m_s > 20.0


def test_the_fitted_plane_drifts_and_the_fitted_copter_is_refused() -> None:
    sc = parse_scenario(STEADY)
    v = SimulatedVehicle(sc, PLANE, realism="ardupilot")
    v.advance_to(4.0)
    k = v.kinematics
    air = (k.v_east_m_s - sc.wind.east_m_s, k.v_north_m_s - sc.wind.north_m_s)  # type: ignore[union-attr]
    assert math.hypot(*air) == pytest.approx(1.062 * k.airspeed_m_s, rel=1e-6)  # ArduPlane's own, through the air
    with pytest.raises(InputError, match="wind: is not modelled for --realism ardupilot copters"):
        SimulatedVehicle(sc, Flavour(Autopilot.ARDUPILOT, VehicleType.COPTER), realism="ardupilot")


def _link(sc, flavour):  # type: ignore[no-untyped-def]
    return VehicleLink(SimulatedVehicle(sc, flavour), LinkConfig(GeoOrigin(47.0, 8.0)))


def _wind_events(frames: list[bytes]) -> list[WindEstimate]:
    conn = Connection(1, 1)
    return [e for f in frames for e in conn.receive_data(f) if isinstance(e, WindEstimate)]


@pytest.mark.parametrize(("flavour", "name", "msg_id"), [(PLANE, "WIND", 168), (PX4_PLANE, "WIND_COV", 231)])
def test_it_reports_its_estimate_as_its_autopilot_does(flavour: Flavour, name: str, msg_id: int) -> None:
    sc = parse_scenario(STEADY)
    link = _link(sc, flavour)
    assert link.intervals_s[name] == 1.0  # streamed by default in a windy scenario
    gcs = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    other = 231 if msg_id == 168 else 168
    for i, result in ((msg_id, mavlink.MAV_RESULT_ACCEPTED), (other, mavlink.MAV_RESULT_DENIED)):
        m = gcs.command_long_encode(1, 1, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0, i, 200_000, 0, 0, 0, 0, 0)
        replies = link.receive(m.pack(gcs), "gcs", 0.0)
        acks = [e for f in replies for e in Connection(1, 1).receive_data(f)]
        assert [a.result for a in acks if hasattr(a, "result")] == [result]
    frames = [f for k in range(100) for f in link.poll(k * 0.01)]  # one second
    winds = _wind_events(frames)
    assert len(winds) == 5 and {w.message for w in winds} == {name}  # at the 5 Hz asked for
    assert (winds[0].east_m_s, winds[0].north_m_s) == pytest.approx(sc.wind.steady_m_s, abs=1e-5)  # type: ignore[union-attr]


def test_calm_air_reports_calm_on_request_only() -> None:
    link = _link(parse_scenario({k: v for k, v in STEADY.items() if k != "wind"}), PLANE)
    assert link.intervals_s["WIND"] is None
    gcs = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    m = gcs.command_long_encode(1, 1, mavlink.MAV_CMD_REQUEST_MESSAGE, 0, 168, 0, 0, 0, 0, 0, 0)
    (w,) = _wind_events(link.receive(m.pack(gcs), "gcs", 0.0))
    assert (w.east_m_s, w.north_m_s, w.problem) == (0.0, 0.0, "")


def test_the_written_trajectory_is_the_ground_track_with_the_wind_columns(tmp_path: Path) -> None:
    from avoidd.files.trajectory_csv import AUTOPILOT_MODE, WIND_COLUMNS, read_trajectory_csv, trajectory_header
    from sim_bridge import Emulator
    from sim_bridge.cli import write_trajectory

    emu = Emulator(parse_scenario(STEADY), autopilot="ardupilot", vehicle_type="plane", realism="ideal")
    emu.vehicle.advance_to(2.0)
    write_trajectory(emu, tmp_path / "t.csv")
    text = (tmp_path / "t.csv").read_text()
    assert text.splitlines()[0] == ",".join(trajectory_header(AUTOPILOT_MODE) + WIND_COLUMNS)
    with (tmp_path / "t.csv").open() as f:
        rows = read_trajectory_csv(f, AUTOPILOT_MODE, "t.csv")
    assert len(rows) == 101 and rows[-1].extra[0] == pytest.approx(0.5)  # straight along the course 0.5 rad
    v = ground_speed_on_course(0.5, 20.0, *emu.vehicle.scenario.wind.steady_m_s)  # type: ignore[union-attr]
    assert math.hypot(rows[-1].x_m, rows[-1].y_m) == pytest.approx(2.0 * v, rel=1e-6)  # at the ground speed
