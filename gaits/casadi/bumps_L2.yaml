name: casadi_bumps_L2
gait:
  step_height: 0.05039999900517361
  step_length: 0.12768964567082336
  cycle_time: 0.24
  body_height: 0.18548797950273557
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: bumps
  level: 2
  calibration_sim_seconds: 29.999999999997698
  search_sim_seconds: 3436.7600000000975
  share_of_search: 0.008729151875602848
  candidates: 3
  calibration_speed: 1.1138310524438597
  calibration_falls: 0
  calibration_max_tilt_deg: 10.806199467399328
  calibration_safe: true
