# Experiment (docs/suite.md): the dearer-fall experiment (curriculum_perceptive_z_fall.yaml)
# with the stairs drawn twice as often as each other kind (curriculum weights 1, 1, 2, 2, 1: 4 of 7
# episodes on stairs, legged_gym's terrain_proportions), nothing else: does more practice on the
# steps lift the stairs curriculum past level 2?
#   python training/train_ppo.py --config training/experiments/curriculum_perceptive_z_fall_stairs.yaml --name curriculum_perceptive_z_fall_stairs_seed0
env:
  action: adaptive
  observation: reference
  residual_scale_z: 0.04
  height_scan:
    x: [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45]
    y: [-0.1, 0.0, 0.1]
    clip: 0.5
  reward: suite
  reward_weights: {fall: -250000.0}
  terrain:
    world: null
    kind: bumps
    level: 0
    seeds: {start: 0, count: 10}
    x_min: -1.0
    x_max: 35.0
    half_width: 2.5
    pad: 2.0
    finish: 8.0
    curriculum: {kinds: [bumps, blocks, stairs_up, stairs_down, slopes], weights: [1.0, 1.0, 2.0, 2.0, 1.0], max_level: 5, start_level: 2}
  episode_seconds: 20.0
  randomize: true
total_timesteps: 6000000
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
checkpoint_every: 300000
eval_every: 300000
eval_terrain_seeds: [10000, 10001, 10002, 10003]
eval_seconds: 17.0
