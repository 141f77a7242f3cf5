# Experiment (docs/suite.md): the curriculum_perceptive_z preset with a fall penalty five
# times the suite reward's, reward_weights: {fall: -250000.0} (-50,000 in the "suite" set: 17 policy
# steps of forward reward at the 1.5 m/s cap; now 83): does a dearer fall buy fewer falls on steps?
#   python training/train_ppo.py --config training/experiments/curriculum_perceptive_z_fall.yaml --name curriculum_perceptive_z_fall_seed0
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
    curriculum: {kinds: [bumps, blocks, stairs_up, stairs_down, slopes], max_level: 5, start_level: 2}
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
