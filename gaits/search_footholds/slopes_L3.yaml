name: search_footholds_slopes_L3
gait:
  step_height: 0.05607075411360711
  step_length: 0.07689315661787986
  cycle_time: 0.25841405004262924
  body_height: 0.14403233162127435
  duty_factor: 0.5
  pattern: trot
source:
  tool: training/search_gait.py
  robot: quadctl
  kind: slopes
  level: 3
  rule: fewest falls, then largest mean distance (training terrains)
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
  final_trials: 8
  final_distance_mean: 11.512228967102374
  final_falls: 0
  search_sim_seconds: 3232.540000000077
  rows: 78
