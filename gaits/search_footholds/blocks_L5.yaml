name: search_footholds_blocks_L5
gait:
  step_height: 0.07094533563206372
  step_length: 0.058859309010366144
  cycle_time: 0.24
  body_height: 0.1563508146320535
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: blocks
  level: 5
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 9.117066161509417
  final_falls: 0
  search_sim_seconds: 3148.140000000064
  rows: 78
