name: casadi_stairs_down_L2
gait:
  step_height: 0.0724999998535351
  step_length: 0.010826103820604827
  cycle_time: 0.4005280267705549
  body_height: 0.17028949492315176
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_down
  level: 2
  calibration_sim_seconds: 54.459999999996214
  search_sim_seconds: 3126.6000000000645
  share_of_search: 0.017418281839696504
  candidates: 7
  calibration_speed: 0.07280974281142233
  calibration_falls: 0
  calibration_max_tilt_deg: 45.23473043618906
  calibration_safe: false
