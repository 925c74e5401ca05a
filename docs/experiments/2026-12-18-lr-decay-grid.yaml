# The learning-rate decay of docs/experiments/2026-12-18-lr-decay.yaml on the whole Table II grid:
# paper-tuned PPO with its rate falling linearly 3e-4 -> 3e-5 over the 2M steps, letters A-F x
# seeds 0-2, the grid of sweeps/letters-tuned.yaml otherwise unchanged. Resumable:
# sila-orchestrate sweep docs/experiments/2026-12-18-lr-decay-grid.yaml --max-concurrent 2
name: letters-tuned-lrdecay-grid
kind: grid
seed: 0
description: "Table II grid, paper-tuned PPO with the learning rate 3e-4 falling linearly to 3e-5 over 2M steps."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B, C, D, E, F]
  motions: ../../../shared/data/deepmimic_motions
  seeds: [0, 1, 2]
  algos: [ppo]
  retargeting: true
  eval_steps: 2000
  train:
    ppo: {preset: paper-tuned, total_steps: 2000000, eval_every: 100000, algo_params: {learning_rate_final: 3.0e-5, learning_rate_anneal_steps: 2000000}}
