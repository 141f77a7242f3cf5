name: tuned
gait:
  step_height: 0.04909999926463555
  step_length: 0.08660021489369767
  cycle_time: 0.43300107446848835
  body_height: 0.19902140778053262
  duty_factor: 0.5
source:
  tool: examples/tune_gait.py
  objective: cot
  level: 4
  required_speed: 0.4
  ipopt_status: Solve_Succeeded
  max_violation: 7.353644568275364e-10
