# Experiment (docs/suite.md): distill_suite.yaml with fixed-gait teachers where they beat a
# kind's teacher. The strongest baseline, the searched fixed gait with footholds
# (gaits/search_footholds/<kind>_L<level>.yaml), teaches a (kind, level) instead of the kind's policy
# where it is first by the checkpoint rule (fewest falls, then distance; a tie keeps the policy) on
# validation trials none of them was chosen on (terrain seeds 10100-10119, reset seeds 5100-5119):
#   python training/evaluate_suite.py --model none --split validation --seed-offset 100 --reset-seed-start 5100 \
#       --extra-model "footholds=policies/adaptive_suite_footholds" \
#       --extra-model "lat1k seed 1=policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed1" \
#       --extra-model "lat1k seed 2=policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k_seed2" \
#       --extra-model "fall x4=policies/adaptive_suite_footholds_stairs_fall1m" \
#       --workers 2 --suite-json training/experiments/teachers_by_level.json \
#       --suite-table runs/teachers_by_level.md --suite-plot runs/teachers_by_level.png
#   python training/distill.py --config training/experiments/distill_suite_gaits.yaml --name distill_suite_gaits
# A gait teacher's action steers the gait parameters in force to its gait (clipped per-step deltas)
# with no foot residuals: in the student's environment, the fixed gait with footholds.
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
  net_arch: [256, 256]
  gradient_steps: 300
  batch_size: 4096
  learning_rate: 0.001
  seed: 0
