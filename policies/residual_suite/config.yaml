env:
  robot: quadctl
  action: residual
  observation: reference
  terrain:
    world: null
    kind: bumps
    level: 0
    seeds:
      start: 0
      count: 10
    x_min: -1.0
    x_max: 35.0
    half_width: 2.5
    resolution: 0.025
    pad: 2.0
    finish: 8.0
    curriculum:
      kinds:
      - bumps
      - blocks
      - stairs_up
      - stairs_down
      - slopes
      max_level: 5
      start_level: 2
      promote_fraction: 0.5
      demote_fraction: 0.5
  gait: null
  residual_scale: 0.01
  reward: suite
  reward_weights: {}
  policy_dt: 0.02
  control_dt: 0.02
  physics_dt: null
  episode_seconds: 20.0
  episode_steps: null
  settle_steps: 250
  randomize: true
  commands: null
  randomization: null
total_timesteps: 6000000
seed: 0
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
checkpoint_every: 300000
eval_every: 300000
eval_terrain_seeds:
- 10000
- 10001
- 10002
- 10003
eval_seconds: 17.0
