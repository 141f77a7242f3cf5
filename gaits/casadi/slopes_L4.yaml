name: casadi_slopes_L4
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
  level: 4
  calibration_sim_seconds: 54.91999999999639
  search_sim_seconds: 2927.3400000000493
  share_of_search: 0.01876105952844407
  candidates: 8
  calibration_speed: 0.031063668025986223
  calibration_falls: 0
  calibration_max_tilt_deg: 29.036091832634884
  calibration_safe: true
