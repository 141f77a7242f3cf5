name: casadi_stairs_down_L5
gait:
  step_height: 0.07999999999715864
  step_length: 0.1281056593368144
  cycle_time: 0.24
  body_height: 0.19420109875054042
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_down
  level: 5
  calibration_sim_seconds: 18.939999999999667
  search_sim_seconds: 2461.6800000000253
  share_of_search: 0.00769393259887535
  candidates: 10
  calibration_speed: 0.5550068070245109
  calibration_falls: 2
  calibration_max_tilt_deg: 61.893474968889485
  calibration_safe: false
