# The residual policy of the terrain suite: the curriculum preset field for field (a test), but the
# reference design's residual mode: 12 foot residuals on the default gait (no gait-parameter
# deltas), so that the suite's residual and adaptive rows differ in the action and nothing else.
env:
  action: residual
  observation: reference
  reward: suite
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
