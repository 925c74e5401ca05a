# The paper's PPO hyperparameter search (Tavella et al., Table I): TPE over the paper's space on the
# authors' tuning motion, in the paper's formulation (preset paper: absolute PD targets, 1024/512 MLP).
# Objective: the final 2000-step cumulative reward, maximised. Median pruning on the evaluations.
# The authors' motion is not shipped with SiLa: it is read from ../shared/data (beside the repo).
# Per-trial budget and trial count are ours (the paper does not state them): 100 trials x 1M steps is
# about 480 CPU-hours at ~580 steps/s; run it on a cluster (cluster.yaml, --address auto).
name: ppo
kind: hyperparameter
seed: 0
description: "PPO search, paper space and formulation, authors' tuning motion."
execution:
  num_cpus_per_trial: 1
hyperparameter:
  algo: ppo
  motion: ../../shared/data/deepmimic_motions/tuning_motion.txt
  trials: 100
  seeds: [0]
  train:
    preset: paper
    total_steps: 1000000
    eval_every: 100000
    n_envs: 1
  space:
    learning_rate: {choices: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5]}
    n_steps: {choices: [512, 1024, 4096]}
    weight_decay: {choices: [1.0e-5, 1.0e-4]}
    batch_size: {choices: [128, 256, 512]}
    gamma: {choices: [0.9, 0.95]}
    log_std_init: {choices: [-3, -2, -1]}
    n_epochs: {choices: [3, 5, 10]}
  pruner: {kind: median, n_startup_trials: 5, n_warmup_steps: 200000}
