name: search_footholds_slopes_L1
gait:
  step_height: 0.06950929763913338
  step_length: 0.09413447797840266
  cycle_time: 0.24
  body_height: 0.19412548840006533
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: slopes
  level: 1
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 18.354312678444135
  final_falls: 1
  search_sim_seconds: 3385.800000000097
  rows: 78
