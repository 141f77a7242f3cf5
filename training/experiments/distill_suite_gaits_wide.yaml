# Experiment (docs/suite.md): distill_suite_gaits.yaml with a wider student (512 x 512
# instead of 256 x 256), everything else the same. The gait-taught students fit their mixture of
# policy and gait labels worse than the policy-only students fit theirs (last fit loss 0.12-0.13
# against 0.075) and walk about 2 m less on bumps; this asks whether capacity is what is missing.
# Written down before any trial of it: the student is the first of iterations 15-19 by the
# checkpoint rule on the selection set (terrain seeds 10000-10019, reset seeds from 5000), and the
# headline only if it ranks first among the suite's policies on validate_policies.py's trials.
#   python training/distill.py --config training/experiments/distill_suite_gaits_wide.yaml --name distill_suite_gaits_wide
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
    curriculum: {kinds: [bumps, blocks, stairs_up, stairs_down, slopes], weights: [1.0, 1.0, 2.0, 2.0, 1.0], max_level: 5, start_level: 5}
  episode_seconds: 20.0
  randomize: true
gait_teachers:
  from: training/experiments/teachers_by_level.json
  gaits: gaits/search_footholds
teachers:
  bumps: policies/adaptive_suite_footholds
  blocks: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed1
  stairs_up: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed2
  stairs_down: policies/adaptive_suite_footholds_stairs_fall1m
  slopes: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed2
distill:
  iterations: 20
  steps_per_iteration: 500
  n_envs: 128
  net_arch: [512, 512]
  gradient_steps: 300
  batch_size: 4096
  learning_rate: 0.001
  seed: 0
