env:
  robot: quadctl
  action: adaptive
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
      start_level: 5
      promote_fraction: 0.5
      demote_fraction: 0.5
      weights:
      - 1.0
      - 1.0
      - 2.0
      - 2.0
      - 1.0
  gait: null
  residual_scale: 0.01
  residual_scale_z: 0.04
  reward: suite
  reward_weights:
    fall: -1000000.0
    lateral: -1000.0
  reward_weights_by_kind:
    bumps:
      fall: -250000.0
    slopes:
      fall: -250000.0
  policy_dt: 0.02
  control_dt: 0.02
  physics_dt: null
  episode_seconds: 20.0
  episode_steps: null
  settle_steps: 250
  randomize: true
  commands: null
  randomization: null
  height_scan:
    x:
    - -0.15
    - -0.1
    - -0.05
    - 0.0
    - 0.05
    - 0.1
    - 0.15
    - 0.2
    - 0.25
    - 0.3
    - 0.35
    - 0.4
    - 0.45
    y:
    - -0.1
    - 0.0
    - 0.1
    clip: 0.5
  footholds:
    lift: 0.3
    drop: 0.75
    radius: 0.04
    max_offset: 0.1
total_timesteps: 1280000
seed: 0
n_envs: 128
vec_env: batched
threads: null
learning_rate: 0.0003
n_steps: 256
batch_size: 512
n_epochs: 5
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
net_arch:
- 256
- 256
log_std_init: -0.5
checkpoint_every: 100000
eval_every: 100000
eval_terrain_seeds:
- 10000
- 10001
- 10002
- 10003
eval_seconds: 17.0
