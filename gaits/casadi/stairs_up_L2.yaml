name: casadi_stairs_up_L2
gait:
  step_height: 0.0724999998535351
  step_length: 0.0228335179437278
  cycle_time: 0.4007320741663212
  body_height: 0.1704630168063238
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_up
  level: 2
  calibration_sim_seconds: 49.899999999996815
  search_sim_seconds: 2911.0000000000487
  share_of_search: 0.017141875644107175
  candidates: 8
  calibration_speed: 0.06927435505553692
  calibration_falls: 0
  calibration_max_tilt_deg: 38.09246150541636
  calibration_safe: true
