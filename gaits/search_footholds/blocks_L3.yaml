name: search_footholds_blocks_L3
gait:
  step_height: 0.0730850781897652
  step_length: 0.07719960256364032
  cycle_time: 0.24888673794141258
  body_height: 0.1602756141468066
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: blocks
  level: 3
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 13.115077606912205
  final_falls: 0
  search_sim_seconds: 3273.780000000076
  rows: 78
