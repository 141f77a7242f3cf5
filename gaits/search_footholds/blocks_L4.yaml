name: search_footholds_blocks_L4
gait:
  step_height: 0.061745528105648206
  step_length: 0.05640685350244669
  cycle_time: 0.24
  body_height: 0.14837945659605503
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: blocks
  level: 4
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 10.225627058901399
  final_falls: 0
  search_sim_seconds: 3195.000000000062
  rows: 78
