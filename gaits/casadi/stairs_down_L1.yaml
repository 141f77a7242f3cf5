name: casadi_stairs_down_L1
gait:
  step_height: 0.055500002491729414
  step_length: 0.09990990749561139
  cycle_time: 0.24000003175154302
  body_height: 0.17000000722511704
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_down
  level: 1
  calibration_sim_seconds: 63.21999999999532
  search_sim_seconds: 3329.2000000000876
  share_of_search: 0.018989547038325623
  candidates: 7
  calibration_speed: 0.709778037622836
  calibration_falls: 0
  calibration_max_tilt_deg: 37.75095870066417
  calibration_safe: true
