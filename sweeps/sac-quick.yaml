# Quick SAC search: 4 TPE trials of 3000 steps on SiLa's shipped letter A, 64x64 nets, a 256-step
# evaluation every 1500 steps, successive halving. About 2 min on 2 cores.
name: sac-quick
kind: hyperparameter
seed: 0
description: "SAC search, quick: 4 trials x 3000 steps, shipped letter A."
execution:
  num_cpus_per_trial: 1
hyperparameter:
  algo: sac
  motion: shipped:A
  trials: 4
  seeds: [0]
  train:
    preset: fast
    total_steps: 3000
    eval_every: 1500
    n_envs: 1
    hidden_sizes: [64, 64]
    algo_params: {learning_starts: 500, buffer_size: 10000}
    overrides: {eval_steps: 256}
  space:
    learning_rate: {low: 1.0e-4, high: 1.0e-3, log: true}
    batch_size: {choices: [64, 128]}
    gamma: {choices: [0.9, 0.95]}
    train_freq: {choices: [16, 32]}
    gradient_steps: {choices: [2, 4]}
  pruner: {kind: successive_halving, min_resource: 1, reduction_factor: 2}
