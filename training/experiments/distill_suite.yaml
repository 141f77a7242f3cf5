# Experiment (docs/suite.md): one student distilled (DAgger) from the policy that is best on
# each terrain kind, picked per kind by the checkpoint rule (fewest falls, then distance) on
# validation trials none of them was chosen on (terrain seeds 10060+, reset seeds 5060+); the
# teachers below are what `teachers: {from: runs/validation_teachers.json}` picks from the record of
#   python training/validate_policies.py policies/adaptive_suite_footholds{,_stairs,_stairs_fall1m,_stairs_fall1m_smooth250k,_stairs_fall1m_smooth250k_lat1k,_stairs_fall1m_smooth250k_lat1k_seed1,_stairs_fall1m_smooth250k_lat1k_seed2} \
#       --seed-start 10060 --reset-seed-start 5060 --workers 2 --json runs/validation_teachers.json
#   python training/distill.py --config training/experiments/distill_suite.yaml --name distill_suite
# The student's environment is the side-step recipe's (the teachers' observation, action and
# footholds) with every member's first levels drawn from 0-5 instead of 0-2, so the data covers
# the hard levels from the first iteration; rewards are not used.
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
  net_arch: [256, 256]
  gradient_steps: 300
  batch_size: 4096
  learning_rate: 0.001
  seed: 0
