"""What the emulated autopilot tells: the periodic and one-shot messages, encoded from the vehicle's state.

Frames are converted here, once (with `avoidd.frames`): MAVLink yaw is clockwise
from north, the core's heading counter-clockwise from east; a positive MAVLink
yaw rate is a right turn, a negative core turn rate. `Telemetry.send(name, now_s)`
encodes one message by its name into the link's pymavlink codec.

Time: ATTITUDE, LOCAL_POSITION_NED and GLOBAL_POSITION_INT carry the vehicle's state at their stamp
(time_boot_ms, whole milliseconds, truncated as an autopilot's millis() is): the vehicle predicted from
its last physics step to that millisecond (`SimulatedVehicle.kinematics_at`), as an autopilot's estimator
predicts its output to the time it sends it. They carried the last physics step's state stamped with the
send time: a pose up to one step (10 ms) older than its stamp, 2.1 m at 300 m/s (docs/timing.md).

The streams and their default intervals (`default_intervals`): HEARTBEAT and
SYS_STATUS at 1 Hz, ATTITUDE and the positions at the link's rate; with
``--realism ardupilot`` also VFR_HUD, and for the plane NAV_CONTROLLER_OUTPUT and
SERVO_OUTPUT_RAW, with ArduPlane's own default of 1 Hz for all of them (the rate it
stays on when it refuses a faster one). VFR_HUD, NAV_CONTROLLER_OUTPUT and
SERVO_OUTPUT_RAW can be asked for in every realism (MAV_CMD_SET_MESSAGE_INTERVAL).
The wind estimate (`sim_bridge.wind`): ArduPilot's WIND or PX4's WIND_COV, each only from its own
autopilot (`OWN_STREAMS`), at 1 Hz in a windy scenario and on request in calm air (then calm).
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.frames import GeoOrigin, ned_from_local, yaw_from_heading, yaw_rate_from_turn_rate
from sim_bridge.modes import Autopilot, Mode, VehicleType, custom_mode
from sim_bridge.simulated_vehicle import SimulatedVehicle
from sim_bridge.wind import wind_from_deg

MAV_TYPE = {
    VehicleType.COPTER: mavlink.MAV_TYPE_QUADROTOR,
    VehicleType.PLANE: mavlink.MAV_TYPE_FIXED_WING,
    VehicleType.ROVER: mavlink.MAV_TYPE_GROUND_ROVER,
}
MAV_AUTOPILOT = {Autopilot.PX4: mavlink.MAV_AUTOPILOT_PX4, Autopilot.ARDUPILOT: mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA}
# flight_sw_version: major << 24 | minor << 16 | patch << 8 | FIRMWARE_VERSION_TYPE_OFFICIAL (dev: 0)
SW_VERSION = {Autopilot.PX4: (1 << 24) | (15 << 16) | 255, Autopilot.ARDUPILOT: (4 << 24) | (5 << 16) | 255}
SW_VERSION_REALISTIC = (4 << 24) | (7 << 16)  # 4.7.0-dev, as the SITL logs were flown
SENSORS = (
    mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mavlink.MAV_SYS_STATUS_SENSOR_GPS
    | mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mavlink.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | mavlink.MAV_SYS_STATUS_AHRS
)
CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
)  # no FTP: clients should not try it (and get a NAK if they do)
# The messages it streams: name -> message id.
STREAMS = {
    "HEARTBEAT": 0,
    "SYS_STATUS": 1,
    "ATTITUDE": 30,
    "LOCAL_POSITION_NED": 32,
    "GLOBAL_POSITION_INT": 33,
    "SERVO_OUTPUT_RAW": 36,
    "NAV_CONTROLLER_OUTPUT": 62,
    "VFR_HUD": 74,
    "HOME_POSITION": 242,
    "WIND": 168,  # ardupilotmega
    "WIND_COV": 231,
}
OWN_STREAMS = {"WIND": Autopilot.ARDUPILOT, "WIND_COV": Autopilot.PX4}  # streams one autopilot has, the other not
WIND_DEFAULT_S = 1.0
ONE_SHOT = {148: "AUTOPILOT_VERSION", 242: "HOME_POSITION"}
ARDUPLANE_DEFAULT_S = 1.0  # ArduPlane's default stream: what the daemon got when its 50 Hz was refused (issue 12)
PWM_TRIM, PWM_SPAN = 1500, 400  # SERVO_OUTPUT_RAW: trim and full deflection (us)


def default_intervals(vehicle: SimulatedVehicle, rate_hz: float) -> dict[str, float | None]:
    """Each stream's interval at start (seconds; None: not streamed until asked for)."""
    period = 1.0 / rate_hz
    out: dict[str, float | None] = {
        "HEARTBEAT": 1.0,
        "SYS_STATUS": 1.0,
        "ATTITUDE": period,
        "LOCAL_POSITION_NED": period,
        "GLOBAL_POSITION_INT": period,
        "HOME_POSITION": None,
        "VFR_HUD": period if vehicle.realistic else None,
        "NAV_CONTROLLER_OUTPUT": None,
        "SERVO_OUTPUT_RAW": None,
        "WIND": WIND_DEFAULT_S if vehicle.windy and not vehicle.flavour.is_px4 else None,
        "WIND_COV": WIND_DEFAULT_S if vehicle.windy and vehicle.flavour.is_px4 else None,
    }
    if vehicle.realistic and vehicle.flavour.is_plane:
        for name in ("ATTITUDE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT", "VFR_HUD", "NAV_CONTROLLER_OUTPUT",
                     "SERVO_OUTPUT_RAW"):  # fmt: skip
            out[name] = ARDUPLANE_DEFAULT_S
    return out


def _ms(t_s: float) -> int:
    return max(0, round(t_s * 1000.0)) & 0xFFFFFFFF


def stamp_s(now_s: float) -> float:
    """The time_boot_ms of a state sent at `now_s`, in seconds: the millisecond it is in (truncated)."""
    return max(0.0, math.floor(now_s * 1000.0 + 1e-6) / 1000.0)


def _cdeg(heading_rad: float) -> int:
    return round(math.degrees(yaw_from_heading(heading_rad)) * 100.0) % 36000


class Telemetry:
    """Encodes the vehicle's messages into `mav` (its send() writes the link's outbox)."""

    def __init__(self, mav: mavlink.MAVLink, vehicle: SimulatedVehicle, origin: GeoOrigin, system_id: int) -> None:
        self._mav, self.vehicle, self.origin, self.system_id = mav, vehicle, origin, system_id

    def send(self, name: str, now_s: float) -> None:
        getattr(self, f"_send_{name.lower()}")(now_s)

    def statustext(self, severity: int, text: str) -> None:
        self._mav.send(self._mav.statustext_encode(severity, text.encode()[:50]))

    def _send_heartbeat(self, now_s: float) -> None:
        v = self.vehicle
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
        if v.mode in (Mode.GUIDED, Mode.AUTO, Mode.RTL, Mode.HOLD, Mode.LOITER):
            base |= mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
        if v.armed:
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        status = mavlink.MAV_STATE_ACTIVE if v.armed else mavlink.MAV_STATE_STANDBY
        f = v.flavour
        self._mav.send(
            self._mav.heartbeat_encode(
                MAV_TYPE[f.vehicle_type], MAV_AUTOPILOT[f.autopilot], base, custom_mode(f, v.mode), status
            )
        )

    def _send_global_position_int(self, now_s: float) -> None:
        t = stamp_s(now_s)
        k = self.vehicle.kinematics_at(t)
        lat, lon, alt = self.origin.to_geodetic(k.pose.x_m, k.pose.y_m, k.altitude_m)
        vn, ve = ned_from_local(k.v_east_m_s, k.v_north_m_s)
        self._mav.send(
            self._mav.global_position_int_encode(
                _ms(t), round(lat * 1e7), round(lon * 1e7), round(alt * 1000.0), round(k.altitude_m * 1000.0),
                round(vn * 100.0), round(ve * 100.0), round(-k.climb_m_s * 100.0), _cdeg(k.pose.heading_rad),
            )
        )  # fmt: skip

    def _send_local_position_ned(self, now_s: float) -> None:
        t = stamp_s(now_s)
        k = self.vehicle.kinematics_at(t)
        north, east = ned_from_local(k.pose.x_m, k.pose.y_m)
        vn, ve = ned_from_local(k.v_east_m_s, k.v_north_m_s)
        self._mav.send(self._mav.local_position_ned_encode(_ms(t), north, east, -k.altitude_m, vn, ve, -k.climb_m_s))

    def _send_attitude(self, now_s: float) -> None:
        """ATTITUDE with the body rates of a steady turn at the heading's rate psi_dot, as the gyros give them:
        p = -psi_dot sin(pitch), q = psi_dot sin(roll) cos(pitch), r = psi_dot cos(roll) cos(pitch) (ArduPlane
        SITL at +30 deg: q 0.091, r 0.160 rad/s while the heading turned at 0.184)."""
        t = stamp_s(now_s)
        k = self.vehicle.kinematics_at(t)
        psi_dot, roll, pitch = yaw_rate_from_turn_rate(k.turn_rate_rad_s), k.roll_rad, k.pitch_rad
        p, q = -psi_dot * math.sin(pitch), psi_dot * math.sin(roll) * math.cos(pitch)
        self._mav.send(
            self._mav.attitude_encode(
                _ms(t), roll, pitch, yaw_from_heading(k.pose.heading_rad), p, q,
                psi_dot * math.cos(roll) * math.cos(pitch),
            )
        )  # fmt: skip

    def _send_vfr_hud(self, now_s: float) -> None:
        k = self.vehicle.kinematics
        heading_deg = round(math.degrees(yaw_from_heading(k.pose.heading_rad))) % 360
        alt_msl = self.origin.alt_m + k.altitude_m
        self._mav.send(
            self._mav.vfr_hud_encode(
                k.airspeed_m_s, k.speed_m_s, heading_deg, round(100.0 * k.throttle), alt_msl, k.climb_m_s
            )
        )

    def _send_nav_controller_output(self, now_s: float) -> None:
        k = self.vehicle.kinematics
        bearing = round(math.degrees(yaw_from_heading(k.pose.heading_rad))) % 360
        self._mav.send(
            self._mav.nav_controller_output_encode(
                math.degrees(k.nav_roll_rad), math.degrees(k.nav_pitch_rad), bearing, bearing, 0, 0.0, 0.0, 0.0
            )
        )

    def _send_servo_output_raw(self, now_s: float) -> None:
        """Throttle (3) and rudder (4) as modelled; aileron (1) and elevator (2) at trim (not modelled)."""
        k = self.vehicle.kinematics
        throttle = round(1000 + 1000 * max(0.0, min(1.0, k.throttle)))
        rudder = round(PWM_TRIM + PWM_SPAN * max(-1.0, min(1.0, k.rudder)))
        self._mav.send(
            self._mav.servo_output_raw_encode(
                round(now_s * 1e6) & 0xFFFFFFFF, 0, PWM_TRIM, PWM_TRIM, throttle, rudder, 0, 0, 0, 0
            )
        )

    def _send_wind(self, now_s: float) -> None:
        """WIND (ArduPilot): where the estimate blows FROM (degrees, as ArduPilot computes it), its speed."""
        east, north = self.vehicle.reported_wind
        self._mav.send(self._mav.wind_encode(wind_from_deg(east, north), math.hypot(east, north), 0.0))

    def _send_wind_cov(self, now_s: float) -> None:
        """WIND_COV (PX4): the estimate north and east, its variance ((uncertainty / 3)^2), the altitude."""
        east, north = self.vehicle.reported_wind
        w = self.vehicle.scenario.wind
        var = (w.uncertainty_m_s / 3.0) ** 2 if w is not None else 0.0
        k = self.vehicle.kinematics
        self._mav.send(
            self._mav.wind_cov_encode(
                round(now_s * 1e6), north, east, 0.0, var, 0.0, self.origin.alt_m + k.altitude_m, 0.0, 0.0
            )
        )

    def _send_sys_status(self, now_s: float) -> None:
        self._mav.send(self._mav.sys_status_encode(SENSORS, SENSORS, SENSORS, 100, 12600, -1, 100, 0, 0, 0, 0, 0, 0))

    def _send_autopilot_version(self, now_s: float) -> None:
        v = self.vehicle
        version = SW_VERSION_REALISTIC if v.realistic else SW_VERSION[v.flavour.autopilot]
        self._mav.send(
            self._mav.autopilot_version_encode(
                CAPABILITIES, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0x5157_0000_0000 + self.system_id
            )
        )

    def _send_home_position(self, now_s: float) -> None:
        start = self.vehicle.scenario.start
        lat, lon, alt = self.origin.to_geodetic(start.x_m, start.y_m)
        north, east = ned_from_local(start.x_m, start.y_m)
        self._mav.send(
            self._mav.home_position_encode(
                round(lat * 1e7), round(lon * 1e7), round(alt * 1000.0), north, east, 0.0, [1.0, 0.0, 0.0, 0.0],
                0.0, 0.0, 0.0, round(now_s * 1e6),
            )
        )  # fmt: skip
