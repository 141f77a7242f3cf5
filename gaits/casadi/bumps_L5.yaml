name: casadi_bumps_L5
gait:
  step_height: 0.07999999999715864
  step_length: 0.1281056593368144
  cycle_time: 0.24
  body_height: 0.19420109875054042
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: bumps
  level: 5
  calibration_sim_seconds: 37.73999999999718
  search_sim_seconds: 3251.4000000000733
  share_of_search: 0.01160730762133122
  candidates: 4
  calibration_speed: 0.9961806311527456
  calibration_falls: 0
  calibration_max_tilt_deg: 21.335360733947265
  calibration_safe: true
