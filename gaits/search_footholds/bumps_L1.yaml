name: search_footholds_bumps_L1
gait:
  step_height: 0.06011087304061678
  step_length: 0.141081021778444
  cycle_time: 0.32011288948688554
  body_height: 0.1952380696934713
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: bumps
  level: 1
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 19.298150175112404
  final_falls: 0
  search_sim_seconds: 3454.0000000001
  rows: 78
