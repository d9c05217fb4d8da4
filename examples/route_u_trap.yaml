# The U trap (#11): a U-shaped obstacle opening towards the vehicle, across the track to the target.
# Against ArduPilot's SITL (ArduCopter, 10 m/s, 0.25 rad/s) the daemon with mission: point_and_go flew
# left and right circles in turn, a figure-eight, inside the U for the whole 150 s and never arrived:
# point-and-go knows nothing of obstacles, and the supervisor alone has no liveness guarantee. The
# planner's route (docs/planner.md) goes round the U's outside and arrives:
#   avoidd simulate examples/route_u_trap.yaml
#   avoidd --sim examples/route_u_trap.yaml --realism ardupilot            # the fitted ArduCopter, over MAVLink
# The U: 128 m wide inside (3.2 r_c), 80 m deep (2 r_c), walls 20 m thick, its mouth 160 m ahead.
name: "route: U trap opening towards the vehicle"
mission: route  # the planner's route, followed; write point_and_go to see the figure-eight
vehicle:  # ArduCopter as flown against SITL: U = 10 m/s, omega_max = 0.25 rad/s (r_c = 40 m)
  speed_m_s: 10.0
  max_turn_rate_rad_s: 0.25
  delay_s: 0.4  # the fitted ArduCopter's yaw reaches 90 % of a step after 0.35-0.45 s (docs/emulator_fit.md)
  step_s: 0.05
  tolerance_m: auto
start: [0.0, 0.0, 0.0]
target: [420.0, 0.0]
arrival_radius_m: 10.0
max_time_s: 150
obstacles:
  - type: polygon
    points: [[160, -84], [260, -84], [260, 84], [160, 84], [160, 64], [240, 64], [240, -64], [160, -64]]
