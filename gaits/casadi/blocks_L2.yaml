name: casadi_blocks_L2
gait:
  step_height: 0.05720000166729511
  step_length: 0.09152464307653257
  cycle_time: 0.268229882691119
  body_height: 0.17000000691984649
  duty_factor: 0.5
  pattern: trot
source:
  tool: examples/tune_gait.py --suite
  kind: blocks
  level: 2
  calibration_sim_seconds: 52.53999999999622
  search_sim_seconds: 3272.300000000076
  share_of_search: 0.016055985086940377
  candidates: 6
  calibration_speed: 0.6801224987019615
  calibration_falls: 0
  calibration_max_tilt_deg: 23.864584539483854
  calibration_safe: true
