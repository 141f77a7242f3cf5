# Experiment (docs/suite.md): distill_suite_gaits.yaml with one policy teacher, so that the
# student's training fits in 90 minutes on this machine's 2 cores: the teacher's PPO run, the
# search of the fixed gaits with footholds that teach beside it, and the distillation.
# The teacher, by the rule written down before any trial of this student: the first by the
# checkpoint rule (fewest falls, then distance) over all five kinds at level 3 on validation trials
# none of them was chosen on (terrain seeds 10060-10079, reset seeds 5060-5079), among the seven
# policies with footholds (the student's observation, action and footholds) whose PPO run leaves
# room for the search and the distillation (the three side-step seeds, 34.2-41.2 min; the other
# four took 57.0-76.8 min):
#   python training/validate_policies.py policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k{,_seed1,_seed2} \
#       --seed-start 10060 --reset-seed-start 5060 --workers 2 --json training/experiments/validation_teachers_lat1k.json
# (seed 0: 7 falls in 100, 9.15 m; seed 1: 8, 8.04 m; seed 2: 16, 12.14 m). The gait teachers are
# distill_suite_gaits.yaml's rule against this teacher (terrain seeds 10100-10119, reset seeds 5100-5119):
#   python training/evaluate_suite.py --model none --split validation --seed-offset 100 --reset-seed-start 5100 \
#       --extra-model "lat1k seed 0=policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k" --workers 2 \
#       --suite-json training/experiments/teacher_by_level_lat1k.json \
#       --suite-table runs/teacher_by_level_lat1k.md --suite-plot runs/teacher_by_level_lat1k.png
#   python training/distill.py --config training/experiments/distill_suite_one_teacher.yaml --name distill_suite_one_teacher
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
  from: training/experiments/teacher_by_level_lat1k.json
  gaits: gaits/search_footholds
teachers:
  bumps: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k
  blocks: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k
  stairs_up: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k
  stairs_down: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k
  slopes: policies/adaptive_suite_footholds_stairs_fall1m_smooth250k_lat1k
distill:
  iterations: 20
  steps_per_iteration: 500
  n_envs: 128
  net_arch: [256, 256]
  gradient_steps: 300
  batch_size: 4096
  learning_rate: 0.001
  seed: 0
