name: casadi_blocks_L1
gait:
  step_height: 0.04655380975434506
  step_length: 0.12810565001769156
  cycle_time: 0.24
  body_height: 0.1941935324462259
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: blocks
  level: 1
  calibration_sim_seconds: 17.839999999998703
  search_sim_seconds: 3371.140000000088
  share_of_search: 0.005291978381199902
  candidates: 2
  calibration_speed: 1.050489734761476
  calibration_falls: 0
  calibration_max_tilt_deg: 22.539208116568567
  calibration_safe: true
