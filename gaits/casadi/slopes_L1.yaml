name: casadi_slopes_L1
gait:
  step_height: 0.046553809752921144
  step_length: 0.12810565001769542
  cycle_time: 0.24
  body_height: 0.1941935324492652
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: slopes
  level: 1
  calibration_sim_seconds: 19.999999999998465
  search_sim_seconds: 3381.7800000000975
  share_of_search: 0.0059140452661018425
  candidates: 2
  calibration_speed: 1.1455270310330532
  calibration_falls: 0
  calibration_max_tilt_deg: 13.382661126832728
  calibration_safe: true
