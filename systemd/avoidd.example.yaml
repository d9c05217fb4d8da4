# avoidd's configuration, every key commented: the two-terminal demo's (README, "The MAVLink service"),
# run from the checkout against sim-bridge: `avoidd run --config systemd/avoidd.example.yaml`.
# Its world is a thesis example beside the checkout (../examples/...), its link the ground station's
# UDP port: to install avoidd as a service, start from systemd/avoidd.yaml instead.
# Every key is checked; an unknown key or a bad value stops the daemon with a one-line error (exit 2).

# The autopilot's MAVLink link, as MAVProxy writes it: udpin:HOST:PORT, udpout:HOST:PORT,
# tcp:HOST:PORT, tcpin:HOST:PORT, or a serial device /dev/ttyACM0[,BAUD] or /dev/ttyACM0:BAUD; or as
# MAVSDK does: udp://[HOST]:PORT and udpin:// (listen; no host: every address), udpout://HOST:PORT,
# tcpout://HOST:PORT (tcp:// too), tcpin://, serial:///dev/ttyACM0:BAUD. check-config shows which it
# understood, resolves the host and checks the serial device without opening it; a serial device
# that is not there yet is waited for (a USB flight controller appears after the computer boots).
# 14550 is where sim-bridge sends by default (and where a ground station listens): on a vehicle, give
# avoidd a link of its own (systemd/avoidd.yaml).
connection: udpin:0.0.0.0:14550

# Only telemetry from this system and component is listened to.
autopilot: {flavour: ardupilot, type: copter, sysid: 1, compid: 1}
# The system id avoidd's own frames carry, as component 196 (MAV_COMP_ID_OBSTACLE_AVOIDANCE); by default
# the autopilot's sysid (a companion is part of the vehicle's system).
#   own_sysid: 1

# The known world: a scenario file's obstacles (paths are relative to this file).
# sensing: scenario (the default: shadow-mapped, chapter 6, when the scenario has a `sensing:` block),
# known (every obstacle known from the start), or {range_m: R} (sensed within R, updated in flight off
# the control tick). The sensed obstacles are the scenario's: in the field a real sensor replaces them.
world: {scenario: ../examples/fig7_02_convex_polygon.yaml, sensing: scenario}
# No-fly zones from the tools you use, beside or instead of a scenario (paths relative to this file):
# GeoJSON (Polygon, MultiPolygon, LineString as a wall, Point with radius_m) and QGroundControl .plan
# geoFence polygons and circles; `inclusion` zones mean "stay inside". Each origin is the geodetic
# point at the local frame's (0, 0); by default the `origin` below. With fence: true the autopilot's
# own fence is downloaded over MAVLink before the daemon flies, and again every fence_refresh_s.
#   world:
#     files:
#       - {path: /etc/avoidd/zones.geojson, origin: [47.397742, 8.545594]}
#       - {path: /etc/avoidd/field.plan}
#     fence: true
#     fence_refresh_s: 30
# Or the vehicle's own range sensors (docs/range_sensing.md, section 9): sensing: mavlink ingests
# OBSTACLE_DISTANCE and DISTANCE_SENSOR from the vehicle's system (autopilot.sysid), any component, into
# the shadow-mapped knowledge (eq. 6.1 on the returns' shadows), updated off the control tick; nothing is
# known beforehand (no scenario, files or fence beside it yet: give vehicle and target). range_m is the R
# the guarantee is checked with at load, (R1) R >= 2 r_c + eps + U (P + L + T_d + 2 tau) + e + sqrt(2)
# (c + p), with P = 1 / rate_hz and L = max_latency_s: a shorter one is refused unless allow_short_range:
# true (then a warning, and no guarantee). The daemon waits for the first scan before it engages (10 s,
# then it stops with an error). Per source (by component id; any other component gets its message's
# default): beam sector (a dense lidar: the minimum over the sector; OBSTACLE_DISTANCE's default), ray
# (one beam of beam_half_width_deg, default 0: ArduPilot's proximity, DISTANCE_SENSOR's default; asserts
# no free area) or points; yaw_offset_deg (mounting, clockwise from the nose); offset_m [forward, right];
# range_error_m (returns widened towards the vehicle by it); angle_error_deg; position_error_m;
# latency_s (the least latency: the sensor clock's map onto the telemetry's); time_error_s (the clock's
# tolerance, counted in U dt); telemetry_clock: true when the source stamps the autopilot's boot clock.
#   world:
#     sensing: mavlink
#     range_m: 60
#     rate_hz: 10
#     max_latency_s: 0.1
#     allow_short_range: false
#     sources:
#       lidar: {component: 158, beam: sector, yaw_offset_deg: 0, range_error_m: 0.05, latency_s: 0.05,
#               time_error_s: 0.0}
#       proximity: {component: 1, beam: ray, telemetry_clock: true}

# U, omega_max, T_d and epsilon: from_scenario, or given here, for example
#   vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: from_autopilot, delay_s: 0.1, tolerance_m: auto}
# from_autopilot: omega_max <= a_max / U from WPNAV_ACCEL or MPC_ACC_HOR (a lower limit read from the
# autopilot always wins). tolerance_m: auto is (T_d + 7 tau) U with tau the tick period.
vehicle: from_scenario

# route: fly the shortest curvature-feasible route to `target` round the known obstacles (docs/planner.md,
# P10: planned off the tick, replanned when pushed off or the world changes; point_and_go, said so, where
# the search finds none; a target no route can reach is an error here, naming `target`);
# point_and_go: fly to `target` (x east, y north, metres; default: the scenario's target) knowing nothing of
# obstacles, the supervisor alone keeping it safe (the thesis' controller: it can circle in a U for ever);
# autopilot: watch the autopilot's own mission and take over into GUIDED/OFFBOARD only for an
# avoidance maneuver, then hand back the mode it found.
# Without this key: world.scenario's mission (a scenario's own default is route), else route.
mission: route
#   target: [2000.0, 500.0]

# The arming rule: when avoidd may command the vehicle at all (docs/arming.md). GUIDED is not consent:
# ArduPilot users take GUIDED for "fly here" from the ground station, and a point_and_go daemon that
# flew every GUIDED vehicle to its own target would fly off with it.
#   command: start disarmed, command nothing whatever the vehicle's mode, until the ground station
#            (system gcs_sysid, ArduPilot's SYSID_MYGCS) sends COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM
#            (400), param1 1, to avoidd's own component (sysid, 196); param1 0 disarms it. Armed, a
#            point_and_go daemon asks for GUIDED once and flies to the target. The vehicle disarming
#            (landing) disarms avoidd too. `avoidd arm --connect udpout:HOST:PORT` is such a ground station.
#   auto:    armed from the start (the same command disarms it).
# Default: command for point_and_go, auto for autopilot (which only takes over to avoid, and hands back).
arming: {rule: command, gcs_sysid: 255}

# The geodetic point of the local frame's (0, 0), or `home` (from HOME_POSITION). This one is
# sim-bridge's default origin (PX4 SITL's home in Zurich).
origin: {lat_deg: 47.397742, lon_deg: 8.545594, alt_m: 488.0}
position_source: global        # GLOBAL_POSITION_INT, or local (LOCAL_POSITION_NED)

rates: {tick_hz: 50, heartbeat_hz: 1}

# Wind (docs/wind.md, section 12): without this section the daemon assumes calm air, and refuses a world
# scenario that has a wind: block. In wind the supervisor flies the maneuver as a circle held on the ground
# (radius R_w), is given the course over the ground (from the ground velocity), and sends the heading rate that
# holds its curvature. source: autopilot reads WIND (ArduPilot) or WIND_COV (PX4), asked for at 5 Hz;
# source: configured flies the wind given here. speed_m_s, from_deg (where it blows FROM, degrees clockwise
# from north) and uncertainty_m_s are the configured wind: with source: autopilot it is flown while the estimate
# is stale (older than stale_s), NaN or not yet received; without it the daemon then refuses to engage. The
# estimate is trusted to estimate_uncertainty_m_s (WIND_COV's variance can raise it), and the supervisor is
# rebuilt (logged with R_w, eps, M_max) when it moves more than hysteresis_m_s from the one flown. A wind no
# maneuver can hold (with its gusts, at or above the airspeed) is refused: at load, or in flight by not engaging.
#   wind:
#     source: autopilot
#     gust_m_s: 2.0
#     gust_rise_s: 2.0
#     estimate_uncertainty_m_s: 1.0
#     hysteresis_m_s: 0.5
#     stale_s: 2.0
#     speed_m_s: 0.0
#     from_deg: 0.0
#     uncertainty_m_s: 8.0

# copter/rover: velocity + yaw rate (SET_POSITION_TARGET_LOCAL_NED, type_mask 0x05C7);
# plane: bank_angle (SET_ATTITUDE_TARGET) or heading (MAV_CMD_GUIDED_CHANGE_HEADING); for ArduPlane start
# from systemd/avoidd.arduplane.yaml (docs/fixed_wing.md).
# backend: pymavlink (on the link above) or mavsdk (PX4 offboard VelocityBodyYawspeed through MAVSDK 4 on a
# second link, mavsdk_address in MAVSDK's URL form; the autopilot must send to it too, e.g. a second
# `sim-bridge --connect udpout:127.0.0.1:14541` or a PX4 MAVLink instance; not for planes).
# Planes only: turn_efficiency: auto (psi_dot / (g tan(roll) / V): 0.70 on ArduPlane, 1 on PX4) or a number;
# guided_p: from_autopilot (ArduPlane's GUIDED_P, which the heading profile's target is derived from) or a number.
setpoint: {profile: velocity_yaw_rate, frame: body_ned, backend: pymavlink, mavsdk_address: "udpin://0.0.0.0:14541"}
#   setpoint: {profile: heading, turn_efficiency: auto, guided_p: from_autopilot}   # a plane: see avoidd.arduplane.yaml

failsafe:
  telemetry_timeout_s: 0.5     # older telemetry: fly the last viable maneuver open loop (still in GUIDED)
  heartbeat_timeout_s: 3.0     # no heartbeat: stop commanding
  send_failure_timeout_s: 10.0 # sending failing this long: exit non-zero (systemd restarts)
  takeover_timeout_s: 3.0      # mission: autopilot, GUIDED not entered this long after asking: give up
  # latency_budget_s: 0.08     # telemetry age + command latency eps allows; default (eps - U tau / 2) / U

conformance:
  speed_tolerance: 0.15        # |U measured - U| / U
  turn_rate_tolerance: 0.2     # |omega measured - omega commanded| / omega_max
  crab_tolerance_rad: 0.1      # |ground track - heading|: the unicycle flies along its heading
  window_s: 2.0
  on_departure: widen          # or refuse (never engage while the vehicle departs from the model)
  recover_below: 0.7           # it conforms again once both are below 0.7 x their tolerance ...
  recover_time_constant_s: 10  # ... and a widened margin returns to epsilon with this time constant
  accel_m_s2: auto             # the speed is judged against what it can reach: WPNAV_ACCEL, MPC_ACC_HOR, ...
  close_rate_loop: true        # learns from unsaturated turns only; never sends more than omega_max
  # A position or heading sample the vehicle cannot have flown to from the last one (docs/link.md) is a
  # departure too: how far a reading may wander between two samples beyond the motion (GPS, compass noise).
  position_noise_m: 5.0
  heading_noise_rad: 0.1

logging: {level: info}        # debug, info, warning, error; file: PATH adds a log file (default: stderr only)

# Every session, both directions, as a standard .tlog (replay it: avoidd replay FILE.tlog --world ...).
# dir: default $STATE_DIRECTORY under systemd (StateDirectory=avoidd: /var/lib/avoidd), else the user's
# state directory $XDG_STATE_HOME/avoidd, by default ~/.local/state/avoidd (created; the log says which
# file). A dir given here that cannot be written stops the daemon; a default that cannot, only warns.
# A session is cut into files of at most max_file_mb, and the directory's recordings are kept under
# max_total_mb by deleting the oldest (a flood of frames cannot fill the disk).
recording: {enabled: true}
#   recording: {enabled: true, dir: /var/lib/avoidd, max_file_mb: 64, max_total_mb: 1024}

# MAVLink 2 signing: the autopilot and avoidd share a 32-byte key, in a file holding 32 raw bytes,
# 64 hex digits or base64 (head -c 32 /dev/urandom | base64 > /etc/avoidd/signing.key), readable by
# avoidd alone (chmod 600: a key file readable by group or others stops the daemon, and so does a
# world-writable configuration). Every frame avoidd sends is signed; unsigned frames are dropped
# (and counted) unless allow_unsigned. link_id tells avoidd's link apart in the signatures.
#   signing: {key_file: /etc/avoidd/signing.key, link_id: 1, allow_unsigned: false}
