# A 10 m/s multicopter that knows nothing in advance and sees through a 60 m lidar: 72 sectors (each the
# minimum over its 5 degrees) at 10 Hz, noise within 5 cm, 2 % of the sectors without information, 50 ms
# latency. (R1) of docs/range_sensing.md asks 48.7 m for it. Over MAVLink the emulator publishes the lidar
# as OBSTACLE_DISTANCE (component 158) and the daemon maps it, with nothing known from this file:
#   avoidd --sim examples/lidar_copter.yaml --speedup 2 --out out/lidar
# The loopback test's world (tests/daemon/test_range_loopback.py).
name: "A copter through its lidar"
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 0.5, delay_s: 0.05, step_s: 0.05}
sensing: {model: ranges, sectors: 72, rate_hz: 10, range_m: 60.0, noise_m: 0.05, dropout: 0.02, latency_s: 0.05}
mission: point_and_go
start: [0.0, 0.0, 0.0]
target: [300.0, 10.0]
arrival_radius_m: 10.0
max_time_s: 60.0
obstacles:
  - {type: circle, center: [150.0, 0.0], radius: 30.0}
  - {type: polygon, points: [[220.0, 40.0], [260.0, 40.0], [260.0, 90.0], [220.0, 90.0]]}
