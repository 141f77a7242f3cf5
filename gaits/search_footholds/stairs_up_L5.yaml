name: search_footholds_stairs_up_L5
gait:
  step_height: 0.03927328454831029
  step_length: 0.020238900989440367
  cycle_time: 0.24
  body_height: 0.17313693473439032
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_up
  level: 5
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 1.1041964426749582
  final_falls: 0
  search_sim_seconds: 2816.340000000032
  rows: 78
