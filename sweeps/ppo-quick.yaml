# Quick PPO search: the paper's PPO space (n_steps and n_epochs cut to what fits), 6 TPE trials of
# 4096 steps on SiLa's shipped letter A, a 256-step evaluation every 2048 steps, median pruning
# after 2 trials. About 2 min on 2 cores. The objective is the final 256-step reward here.
name: ppo-quick
kind: hyperparameter
seed: 0
description: "PPO search, quick: 6 trials x 4096 steps, shipped letter A."
execution:
  num_cpus_per_trial: 1
hyperparameter:
  algo: ppo
  motion: shipped:A
  trials: 6
  seeds: [0]
  train:
    preset: fast
    total_steps: 4096
    eval_every: 2048
    n_envs: 1
    hidden_sizes: [64, 64]
    overrides: {eval_steps: 256}
  space:
    learning_rate: {choices: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5]}
    n_steps: {choices: [512, 1024]}
    weight_decay: {choices: [1.0e-5, 1.0e-4]}
    batch_size: {choices: [128, 256, 512]}
    gamma: {choices: [0.9, 0.95]}
    log_std_init: {choices: [-3, -2, -1]}
    n_epochs: {choices: [3, 5]}
  pruner: {kind: median, n_startup_trials: 2, n_warmup_steps: 0}
