name: search_footholds_slopes_L4
gait:
  step_height: 0.07979310967963818
  step_length: 0.056840383799019345
  cycle_time: 0.24450168169284967
  body_height: 0.15136296602234653
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: slopes
  level: 4
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 9.865727065005728
  final_falls: 0
  search_sim_seconds: 3168.580000000071
  rows: 78
