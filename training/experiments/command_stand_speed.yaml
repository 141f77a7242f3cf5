# Experiment (not shipped; README, Velocity commands): the command preset with a linear penalty on
# the trunk's horizontal speed under the zero command, reward_weights: {stand_speed: -2.0}, seed 1.
#   python training/train_ppo.py --config training/experiments/command_stand_speed.yaml --name command_stand_seed1
env:
  action: adaptive
  observation: proprio
  reward: tracking
  reward_weights: {stand_speed: -2.0}
  terrain:
    world: null
    kind: bumps
    level: 3
    seeds: {start: 0, count: 50}
    x_min: -15.0
    x_max: 15.0
    half_width: 10.0
    resolution: 0.05
  episode_seconds: 20.0
  randomize: true
  commands:
    ranges: {vx: [-0.5, 1.2], vy: [-0.4, 0.4], yaw_rate: [-1.5, 1.5]}
    zero_probability: [0.15, 0.5, 0.4]
    resample_seconds: 5.0
    stand_probability: 0.15
total_timesteps: 8000000
seed: 1
n_envs: 128
vec_env: batched
learning_rate: 0.0003
n_steps: 16
batch_size: 512
n_epochs: 5
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
net_arch: [128, 128]
log_std_init: -0.5
checkpoint_every: 400000
eval_every: 400000
eval_terrain_seeds: [10000, 10001, 10002, 10003]
eval_seconds: 17.0
