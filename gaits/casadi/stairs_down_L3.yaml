name: casadi_stairs_down_L3
gait:
  step_height: 0.07999999922575174
  step_length: 0.029279802124877796
  cycle_time: 0.40076482559712556
  body_height: 0.17049087874995575
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: stairs_down
  level: 3
  calibration_sim_seconds: 45.219999999997654
  search_sim_seconds: 2837.8600000000456
  share_of_search: 0.01593454222547868
  candidates: 10
  calibration_speed: 0.15706806689967603
  calibration_falls: 1
  calibration_max_tilt_deg: 60.12175792222747
  calibration_safe: false
