# SAC hyperparameter search on the authors' tuning motion. The paper tunes PPO only and gives no
# SAC space; this space (around SB3's defaults and the presets' values) and the budget are ours.
# Successive halving prunes on the evaluations.
name: sac
kind: hyperparameter
seed: 0
description: "SAC search, our space, paper formulation, authors' tuning motion."
execution:
  num_cpus_per_trial: 1
hyperparameter:
  algo: sac
  motion: ../../shared/data/deepmimic_motions/tuning_motion.txt
  trials: 60
  seeds: [0]
  train:
    preset: paper
    total_steps: 500000
    eval_every: 50000
    n_envs: 1
  space:
    learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
    batch_size: {choices: [128, 256, 512]}
    gamma: {choices: [0.9, 0.95]}
    tau: {choices: [0.005, 0.01, 0.02]}
    train_freq: {choices: [8, 32, 64]}
    gradient_steps: {choices: [1, 4, 8]}
    log_std_init: {choices: [-3, -2, -1]}
  pruner: {kind: successive_halving, min_resource: 2, reduction_factor: 3}
