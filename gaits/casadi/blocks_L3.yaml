name: casadi_blocks_L3
gait:
  step_height: 0.07079999992329518
  step_length: 0.010826103811078546
  cycle_time: 0.40052802641811547
  body_height: 0.17028949462346438
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: blocks
  level: 3
  calibration_sim_seconds: 52.219999999996546
  search_sim_seconds: 3095.080000000052
  share_of_search: 0.016871938689790138
  candidates: 8
  calibration_speed: 0.027819431875673515
  calibration_falls: 0
  calibration_max_tilt_deg: 19.281574291269024
  calibration_safe: true
