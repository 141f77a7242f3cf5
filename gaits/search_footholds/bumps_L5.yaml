name: search_footholds_bumps_L5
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
  kind: bumps
  level: 5
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 18.33939478452378
  final_falls: 0
  search_sim_seconds: 3397.1000000000895
  rows: 78
