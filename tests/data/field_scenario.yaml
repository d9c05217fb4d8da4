name: field from a QGroundControl .plan
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 1.0, delay_s: 0.2, step_s: 0.1}
start: [-200.0, -150.0, 0.0]
target: [300.0, 200.0]
arrival_radius_m: 20.0
world_files:
  - {path: field.plan, origin: [47.3980, 8.5460]}
