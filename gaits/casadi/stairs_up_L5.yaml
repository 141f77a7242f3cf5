name: casadi_stairs_up_L5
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
  level: 5
  calibration_sim_seconds: 28.859999999998838
  search_sim_seconds: 2859.3200000000506
  share_of_search: 0.010093308898618666
  candidates: 10
  calibration_speed: -0.005075613163603566
  calibration_falls: 1
  calibration_max_tilt_deg: 61.95778206441338
  calibration_safe: false
