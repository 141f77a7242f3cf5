name: casadi_stairs_down_L4
gait:
  step_height: 0.076445311500057
  step_length: 0.024742811594949645
  cycle_time: 0.38724325620709776
  body_height: 0.15918039043887933
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_down
  level: 4
  calibration_sim_seconds: 26.559999999999135
  search_sim_seconds: 2530.9400000000187
  share_of_search: 0.01049412471255697
  candidates: 10
  calibration_speed: 0.1591681442586948
  calibration_falls: 1
  calibration_max_tilt_deg: 63.53063147397581
  calibration_safe: false
