# Experiment (docs/suite.md): the smooth-ground experiment
# (curriculum_perceptive_z_fall_footholds_stairs_fall1m_smooth250k.yaml) with the lateral-speed
# penalty at -1,000 per m/s (the suite set's -2 is 0.1 % of its forward term's 2,000), nothing else:
# that policy side-stepped at about 0.2 m/s and left the 5 m-wide courses at their side in 197 of
# 500 test trials, which the reward barely priced (0.4 per step against ~2,200 for walking forward).
# At -1,000 a side step costs half of what walking forward at the same speed earns.
#   python training/train_ppo.py --config training/experiments/curriculum_perceptive_z_fall_footholds_stairs_fall1m_smooth250k_lat1k.yaml --name curriculum_perceptive_z_fall_footholds_stairs_fall1m_smooth250k_lat1k_seed0
env:
  action: adaptive
  observation: reference
  residual_scale_z: 0.04
  footholds: {lift: 0.3, drop: 0.75, radius: 0.04, max_offset: 0.1}
  height_scan:
    x: [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45]
    y: [-0.1, 0.0, 0.1]
    clip: 0.5
  reward: suite
  reward_weights: {fall: -1000000.0, lateral: -1000.0}
  reward_weights_by_kind: {bumps: {fall: -250000.0}, slopes: {fall: -250000.0}}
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
