name: casadi_bumps_L3
gait:
  step_height: 0.060600000996980576
  step_length: 0.12810565933680218
  cycle_time: 0.24
  body_height: 0.19420109874040276
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: bumps
  level: 3
  calibration_sim_seconds: 29.17999999999779
  search_sim_seconds: 3401.5200000000937
  share_of_search: 0.008578517839082818
  candidates: 3
  calibration_speed: 1.01179683567596
  calibration_falls: 0
  calibration_max_tilt_deg: 20.448185734080504
  calibration_safe: true
