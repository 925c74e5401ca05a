# Table II under the paper's formulation with the searched values: the authors' letters A-F x seeds
# 0-2 x {PPO, SAC} `paper-tuned` for 2M env steps (25x fewer than the paper's 50M PPO steps, 10x
# fewer than its 20M SAC steps), plus retargeting per letter, on the authors' motions
# (../shared/data). About 18 runs x 19 CPU-minutes (PPO) and 18 x 40 (SAC); the paper's 10 seeds on
# a cluster: the same spec with seeds [0, ..., 9] and `--address auto`.
# `sila-orchestrate report artifacts/letters-tuned` writes the table beside the paper's numbers and
# the per-step reward curves per letter.
name: letters-tuned
kind: grid
seed: 0
description: "Table II: 6 letters x 3 seeds x {PPO, SAC} paper-tuned (2M steps), paper formulation, authors' motions."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B, C, D, E, F]
  motions: ../../shared/data/deepmimic_motions
  seeds: [0, 1, 2]
  algos: [ppo, sac]
  retargeting: true
  eval_steps: 2000
  train:
    ppo: {preset: paper-tuned, total_steps: 2000000, eval_every: 100000}
    sac: {preset: paper-tuned, total_steps: 2000000, eval_every: 100000}
