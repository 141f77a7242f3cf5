name: casadi_blocks_L5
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
  level: 5
  calibration_sim_seconds: 54.91999999999631
  search_sim_seconds: 2932.3200000000425
  share_of_search: 0.018729197359086153
  candidates: 8
  calibration_speed: 0.0209888397526476
  calibration_falls: 0
  calibration_max_tilt_deg: 22.863358620886114
  calibration_safe: true
