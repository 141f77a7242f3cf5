# Go1's adaptive policy (policies/go1_adaptive/): adaptive_batched.yaml on Unitree Go1 (the
# robot-descriptions extra, pip install quadctl[robots]). The environment scales its numbers to
# Go1 (quadctl.envs.scaling: gait ranges, action scales and reward speeds by dynamic similarity);
# the smooth bumps' level 4 is relative to Go1's hip height (0.25 m). The course runs to x = 40 m,
# longer than a 30 s episode walks, so neither training nor the 17 s evaluation leaves the terrain
# (training/evaluate.py walks the baseline on the same course). The same budget and samples per
# update as adaptive_batched.yaml (2.4 M steps, 128 x 16 per rollout).
env:
  robot: go1
  action: adaptive
  observation: reference
  reward: robust
  terrain: {world: null, level: 4, seeds: {start: 0, count: 200}, x_max: 40.0, half_width: 2.0}
  episode_seconds: 30.0
  randomize: true
total_timesteps: 2400000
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
checkpoint_every: 200000
eval_every: 200000
eval_terrain_seeds: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007]
eval_seconds: 17.0
