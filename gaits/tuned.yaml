name: tuned
gait:
  step_height: 0.04909999923002581
  step_length: 0.0961715905241391
  cycle_time: 0.42742929121839596
  body_height: 0.1939324154394142
  duty_factor: 0.5
source:
  tool: examples/tune_gait.py
  objective: cot
  level: 4
  required_speed: 0.45
  ipopt_status: Solve_Succeeded
  max_violation: 7.699741955136119e-10
