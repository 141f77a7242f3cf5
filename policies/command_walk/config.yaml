env:
  robot: quadctl
  action: adaptive
  observation: proprio
  terrain:
    world: null
    kind: bumps
    level: 3
    seeds:
      start: 0
      count: 50
    x_min: -15.0
    x_max: 15.0
    half_width: 10.0
    resolution: 0.05
    pad: 0.0
    finish: null
    curriculum: null
  gait: null
  residual_scale: 0.01
  reward: tracking
  reward_weights: {}
  policy_dt: 0.02
  control_dt: 0.02
  physics_dt: null
  episode_seconds: 20.0
  episode_steps: null
  settle_steps: 250
  randomize: true
  commands:
    ranges:
      vx:
      - -0.5
      - 1.2
      vy:
      - -0.4
      - 0.4
      yaw_rate:
      - -1.5
      - 1.5
    zero_probability:
    - 0.15
    - 0.5
    - 0.4
    resample_seconds: 5.0
    stand_probability: 0.15
  randomization: null
total_timesteps: 8000000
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
log_std_init: -0.5
checkpoint_every: 400000
eval_every: 400000
eval_terrain_seeds:
- 10000
- 10001
- 10002
- 10003
eval_seconds: 17.0
