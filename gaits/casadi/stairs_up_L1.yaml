name: casadi_stairs_up_L1
gait:
  step_height: 0.0555000024917305
  step_length: 0.09049276396348507
  cycle_time: 0.2787253134792708
  body_height: 0.17000000677705296
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_up
  level: 1
  calibration_sim_seconds: 51.699999999996294
  search_sim_seconds: 3073.040000000047
  share_of_search: 0.01682373154921365
  candidates: 6
  calibration_speed: 0.6599440028601828
  calibration_falls: 0
  calibration_max_tilt_deg: 26.212198581672453
  calibration_safe: true
