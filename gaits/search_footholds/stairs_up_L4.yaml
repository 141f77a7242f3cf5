name: search_footholds_stairs_up_L4
gait:
  step_height: 0.027227167227645843
  step_length: 0.0485747659832112
  cycle_time: 0.40990597861704015
  body_height: 0.13278415137083946
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_up
  level: 4
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 2.420749854584793
  final_falls: 0
  search_sim_seconds: 2906.520000000039
  rows: 78
