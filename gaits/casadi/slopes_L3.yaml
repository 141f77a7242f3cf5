name: casadi_slopes_L3
gait:
  step_height: 0.06840000004372494
  step_length: 0.03753951257813001
  cycle_time: 0.4007285387297791
  body_height: 0.17046000933379224
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: slopes
  level: 3
  calibration_sim_seconds: 53.69999999999642
  search_sim_seconds: 3018.020000000051
  share_of_search: 0.017793122643320957
  candidates: 7
  calibration_speed: 0.12530245827125275
  calibration_falls: 0
  calibration_max_tilt_deg: 37.70159861040947
  calibration_safe: true
