name: search_footholds_stairs_up_L1
gait:
  step_height: 0.07671466751524592
  step_length: 0.06647287061825125
  cycle_time: 0.24
  body_height: 0.15318312565188225
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_up
  level: 1
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 12.115417410702538
  final_falls: 0
  search_sim_seconds: 3105.9400000000605
  rows: 78
