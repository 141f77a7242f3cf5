name: search_footholds_stairs_down_L3
gait:
  step_height: 0.05503579154916301
  step_length: 0.08554668597285278
  cycle_time: 0.27043496090298436
  body_height: 0.1465199405845538
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_down
  level: 3
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 10.400176120244428
  final_falls: 0
  search_sim_seconds: 3179.2400000000684
  rows: 78
