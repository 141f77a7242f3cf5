name: casadi_stairs_up_L3
gait:
  step_height: 0.07999999922575174
  step_length: 0.004260062300502778
  cycle_time: 0.4003372263220383
  body_height: 0.1701273891916302
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_up
  level: 3
  calibration_sim_seconds: 56.81999999999644
  search_sim_seconds: 2899.760000000052
  share_of_search: 0.019594725080694753
  candidates: 10
  calibration_speed: 0.02178589396671316
  calibration_falls: 0
  calibration_max_tilt_deg: 57.07101809727778
  calibration_safe: false
