# A 22 m/s fixed-wing (ArduPlane's AIRSPEED_CRUISE) and one block ahead of it: the world the daemon's
# ArduPlane tests fly (tests/daemon/test_fixed_wing_loopback.py). Flown over MAVLink by the emulator fitted
# to ArduPlane's SITL (the default for --autopilot ardupilot --type plane):
#   avoidd --sim examples/plane_obstacle_ahead.yaml --autopilot ardupilot --type plane --out out/plane
# delay_s 0.5 stands for ArduPlane's roll response (docs/fixed_wing.md, section 7); step_s 0.04: its 25 Hz.
name: "A fixed-wing and one block (ArduPlane)"
vehicle: {speed_m_s: 22.0, max_turn_rate_rad_s: 0.25, delay_s: 0.5, step_s: 0.04}
mission: point_and_go
start: [0.0, 0.0, 0.0]
target: [1300.0, 0.0]
arrival_radius_m: 60.0
max_time_s: 150.0
obstacles:
  - {type: polygon, points: [[520.0, -70.0], [640.0, -70.0], [640.0, 70.0], [520.0, 70.0]]}
