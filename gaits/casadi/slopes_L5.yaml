name: casadi_slopes_L5
gait:
  step_height: 0.07999999922575174
  step_length: 0.010826103880022682
  cycle_time: 0.4005280289688104
  body_height: 0.17028949679238162
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: slopes
  level: 5
  calibration_sim_seconds: 48.43999999999701
  search_sim_seconds: 2665.3400000000274
  share_of_search: 0.018174041585687573
  candidates: 8
  calibration_speed: 0.02899419192351512
  calibration_falls: 0
  calibration_max_tilt_deg: 37.5462791712275
  calibration_safe: true
