name: search_footholds_slopes_L5
gait:
  step_height: 0.021369197615465855
  step_length: 0.08778898993248034
  cycle_time: 0.28459195538605364
  body_height: 0.13912873853266647
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: slopes
  level: 5
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 8.008145511155874
  final_falls: 0
  search_sim_seconds: 3060.9800000000637
  rows: 78
