name: search_footholds_slopes_L2
gait:
  step_height: 0.05309553624676941
  step_length: 0.08041627859340066
  cycle_time: 0.24
  body_height: 0.14256810259717237
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: slopes
  level: 2
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 14.031491050081126
  final_falls: 0
  search_sim_seconds: 3254.84000000008
  rows: 78
