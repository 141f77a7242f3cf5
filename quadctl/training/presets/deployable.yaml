# The deployable policy (policies/deployable/): what a robot can run. The adaptive action with
# gait-parameter offsets (param_action: offset) over the tuned fixed gait of bumps level 4
# (gaits/search/bumps_L4.yaml, found by training/search_gait.py on training terrains), the
# robot-measurable "proprio" observation (gravity direction and gyro from the IMU, the body-frame
# velocity a state estimator gives, joint positions and velocities, foot contacts; 41-D with the gait
# parameters; no world position), the robust reward with its forward term capped at 0.7 m/s (a speed
# to hold, not to race), 22 m courses, trained under domain randomisation (quadctl.envs.randomization),
# per episode: feet friction x0.35-1.25, every link's mass x0.9-1.1, trunk mass +0-25 %, trunk centre
# of mass +-2 cm, servo kp x0.75-1.15, torque limit x0.85-1.1, action latency 0-2 policy steps
# (0-40 ms), observation noise at the base scales, and pushes of 0-0.45 m/s in any horizontal
# direction every 3.5 s. The test conditions (training/evaluate_perturbations.py: friction x0.3,
# trunk +30 %, kp -30 %, 0.5 m/s lateral pushes every 3 s) lie outside these ranges; the 40 ms
# latency is at their edge. Exploration noise std 0.14 (log_std_init -2.0). Seed 1: the shipped run
# (deployable_seed1; its checkpoint chosen with select_checkpoint.py --corner).
#
# Why offsets and the tuned start (README, Robustness; CHANGELOG 0.6.0): the previous deployable
# policy (accumulated deltas from the default gait, std 0.61) pinned its step length at 0 and walked
# 6.6 m in 17 s by chattering its foot residuals, keeping 43 % of that under all perturbations
# together. With deltas, two runs started from the tuned gait lost it within 0.8 M steps whatever the
# exploration noise: any bias in the mean action is integrated into the parameters.
env:
  action: adaptive
  param_action: offset
  observation: proprio
  reward: robust
  reward_weights: {forward_cap: 0.7}
  gait:
    step_height: 0.06950929763913338
    step_length: 0.09413447797840266
    cycle_time: 0.24
    body_height: 0.19412548840006533
  terrain: {world: null, level: 4, seeds: {start: 0, count: 200}, x_max: 21.0}
  episode_seconds: 30.0
  randomize: true
  randomization:
    friction: [0.35, 1.25]
    link_mass: [0.9, 1.1]
    trunk_mass: [0.0, 0.25]
    com_offset: 0.02
    servo_gain: [0.75, 1.15]
    torque_limit: [0.85, 1.1]
    latency_steps: [0, 2]
    obs_noise: 1.0
    push_interval: 3.5
    push_speed: [0.0, 0.45]
    push_lateral: false
total_timesteps: 4000000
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
log_std_init: -2.0
checkpoint_every: 200000
eval_every: 200000
eval_terrain_seeds: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007]
eval_seconds: 17.0
