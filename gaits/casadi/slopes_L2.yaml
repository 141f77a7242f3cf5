name: casadi_slopes_L2
gait:
  step_height: 0.05560000242937583
  step_length: 0.1281056593368086
  cycle_time: 0.24
  body_height: 0.194201098746115
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: slopes
  level: 2
  calibration_sim_seconds: 28.399999999997874
  search_sim_seconds: 3315.960000000076
  share_of_search: 0.008564638897935205
  candidates: 3
  calibration_speed: 0.8178110330095116
  calibration_falls: 0
  calibration_max_tilt_deg: 25.977163747872094
  calibration_safe: true
