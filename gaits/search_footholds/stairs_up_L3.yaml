name: search_footholds_stairs_up_L3
gait:
  step_height: 0.0489650374355559
  step_length: 0.06865352935497292
  cycle_time: 0.41202091086035514
  body_height: 0.17248760896327947
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_up
  level: 3
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 4.778100709854051
  final_falls: 0
  search_sim_seconds: 3093.3400000000584
  rows: 78
