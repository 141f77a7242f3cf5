name: casadi_bumps_L4
gait:
  step_height: 0.06910000017309396
  step_length: 0.1281056593367208
  cycle_time: 0.24
  body_height: 0.1942010986681016
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: bumps
  level: 4
  calibration_sim_seconds: 27.33999999999799
  search_sim_seconds: 3335.320000000087
  share_of_search: 0.008197114519745415
  candidates: 3
  calibration_speed: 1.0681784925104882
  calibration_falls: 0
  calibration_max_tilt_deg: 19.444314049497226
  calibration_safe: true
