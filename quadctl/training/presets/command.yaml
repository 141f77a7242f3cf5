# The command policy (policies/command_walk/, quadctl/CommandWalk-v0): the adaptive-gait action
# over the command-following gait, the robot-measurable "proprio" observation with the command
# (44-D), the "tracking" reward. Commands over the whole box (vx -0.5..1.2 m/s, vy +-0.4 m/s,
# yaw rate +-1.5 rad/s), zero components with probabilities 0.15 / 0.5 / 0.4, the whole command
# zero (stand still) with probability 0.15 on top (without it an all-zero command was 3 % of the
# draws and the policy drifted and fell when told to stand on rough ground), resampled at
# exponential intervals of 5 s mean. Smooth bumps at the middle level (3) on 50 training terrains
# of 30 m x 20 m around the start; the evaluation (training/evaluate_commands.py) uses flat ground
# and held-out test terrains of the same kind and level. The batched environment, 128 x 16 samples
# per rollout, as adaptive_batched.yaml. The shipped policy is this preset with --seed 1. (A run
# with the stand-still penalty, reward_weights: {stand_still: -0.5}, for 5 M steps tracked worse on
# validation terrain and drifted as far when told to stand: README, Velocity commands.)
env:
  action: adaptive
  observation: proprio
  reward: tracking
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
seed: 0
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
