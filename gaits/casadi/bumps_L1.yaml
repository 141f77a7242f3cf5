name: casadi_bumps_L1
gait:
  step_height: 0.04655380975077005
  step_length: 0.1281056500177013
  cycle_time: 0.24
  body_height: 0.19419353245385712
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: bumps
  level: 1
  calibration_sim_seconds: 19.999999999998465
  search_sim_seconds: 3454.1800000001
  share_of_search: 0.0057900862143831205
  candidates: 2
  calibration_speed: 1.1933655277693056
  calibration_falls: 0
  calibration_max_tilt_deg: 10.317416513621014
  calibration_safe: true
