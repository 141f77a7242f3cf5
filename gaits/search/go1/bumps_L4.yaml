name: search_go1_bumps_L4
gait:
  step_height: 0.07816755991833213
  step_length: 0.21378942154564598
  cycle_time: 0.31196152230403157
  body_height: 0.2077723811607944
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: go1
  kind: bumps
  level: 4
  rule: fewest falls, then largest mean distance (training terrains)
  final_trials: 8
  final_distance_mean: 21.960648657538663
  final_falls: 0
  search_sim_seconds: 3227.5200000000796
  rows: 78
