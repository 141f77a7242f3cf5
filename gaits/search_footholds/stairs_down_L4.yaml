name: search_footholds_stairs_down_L4
gait:
  step_height: 0.039015259283596615
  step_length: 0.08545268744772105
  cycle_time: 0.32713723160940383
  body_height: 0.1644460192225659
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: stairs_down
  level: 4
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 9.35246739172205
  final_falls: 0
  search_sim_seconds: 3073.380000000054
  rows: 78
