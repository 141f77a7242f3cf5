name: casadi_stairs_up_L4
gait:
  step_height: 0.07999999922575174
  step_length: 0.005133539188392275
  cycle_time: 0.4003658697117635
  body_height: 0.17015170659158227
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_up
  level: 4
  calibration_sim_seconds: 47.819999999997066
  search_sim_seconds: 2835.300000000048
  share_of_search: 0.016865940112156124
  candidates: 9
  calibration_speed: 0.004404814715543624
  calibration_falls: 0
  calibration_max_tilt_deg: 52.287325721181176
  calibration_safe: false
