name: casadi_blocks_L4
gait:
  step_height: 0.07999999922575174
  step_length: 0.008441979933010706
  cycle_time: 0.400465265935736
  body_height: 0.17023614940408768
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: blocks
  level: 4
  calibration_sim_seconds: 53.659999999996444
  search_sim_seconds: 3107.4200000000615
  share_of_search: 0.017268344800508262
  candidates: 8
  calibration_speed: 0.0387335377611354
  calibration_falls: 0
  calibration_max_tilt_deg: 29.31274260617492
  calibration_safe: true
