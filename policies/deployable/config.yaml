env:
  robot: quadctl
  action: adaptive
  param_action: offset
  observation: proprio
  terrain:
    world: null
    kind: bumps
    level: 4
    seeds:
      start: 0
      count: 200
    x_min: -1.0
    x_max: 21.0
    half_width: 1.5
    resolution: 0.025
    pad: 0.0
    finish: null
    curriculum: null
  gait:
    step_height: 0.06950929763913338
    step_length: 0.09413447797840266
    cycle_time: 0.24
    body_height: 0.19412548840006533
    duty_factor: 0.5
    pattern: trot
  residual_scale: 0.01
  reward: robust
  reward_weights:
    forward_cap: 0.7
  policy_dt: 0.02
  control_dt: 0.02
  physics_dt: null
  episode_seconds: 30.0
  episode_steps: null
  settle_steps: 250
  randomize: true
  commands: null
  randomization:
    friction:
    - 0.35
    - 1.25
    link_mass:
    - 0.9
    - 1.1
    trunk_mass:
    - 0.0
    - 0.25
    com_offset: 0.02
    servo_gain:
    - 0.75
    - 1.15
    torque_limit:
    - 0.85
    - 1.1
    latency_steps:
    - 0
    - 2
    obs_noise: 1.0
    push_interval: 3.5
    push_speed:
    - 0.0
    - 0.45
    push_lateral: false
total_timesteps: 4000000
seed: 1
n_envs: 128
vec_env: batched
threads: null
learning_rate: 0.0003
n_steps: 16
batch_size: 512
n_epochs: 5
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
net_arch:
- 128
- 128
log_std_init: -2.0
checkpoint_every: 200000
eval_every: 200000
eval_terrain_seeds:
- 10000
- 10001
- 10002
- 10003
- 10004
- 10005
- 10006
- 10007
eval_seconds: 17.0
