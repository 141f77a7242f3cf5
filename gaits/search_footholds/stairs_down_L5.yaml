name: search_footholds_stairs_down_L5
gait:
  step_height: 0.03463543511588636
  step_length: 0.06525678849517028
  cycle_time: 0.3440502678125777
  body_height: 0.14411303665602326
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_down
  level: 5
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 6.059260910076078
  final_falls: 0
  search_sim_seconds: 3067.3200000000584
  rows: 78
