# The world of figure 7.19 seen through a range sensor instead of the thesis' object-level one: a 72-sector
# lidar (each sector the minimum over its 5 degrees) at 10 Hz, 2500 m range, noise within 1 m, 2 % of the
# sectors without information, 50 ms latency. Knowledge follows eq. 6.1 on the returns' shadows
# (docs/range_sensing.md); the guarantee needs range_m >= 2131.1 m for this vehicle (there, (R1)).
name: lidar_multiple
vehicle: {speed_m_s: 300.0, max_turn_rate_rad_s: 0.3, delay_s: 0.02, step_s: 0.01, tolerance_m: auto}
sensing: {model: ranges, sectors: 72, rate_hz: 10, range_m: 2500.0, noise_m: 1.0, dropout: 0.02, latency_s: 0.05}
start: [-3000.0, -500.0, 0.0]
target: [11000.0, 7000.0]
max_time_s: 200.0
obstacles:
  - {type: polygon, points: [[500, 0], [1700, -200], [1900, 1000], [700, 1200]]}
  - {type: polygon, points: [[4500, 2700], [6000, 2700], [6000, 3300], [5100, 3300], [5100, 4400], [4500, 4400]]}
  - {type: polygon, points: [[8200, 3500], [9500, 4000], [8400, 5000]]}
  - {type: polygon, points: [[4300, -1500], [5800, -1200], [6100, 0], [5100, 500], [4100, -400]]}
