# The paper's PPO hyperparameter search (Tavella et al., Table I): TPE over the paper's space on the
# authors' tuning motion, in the paper's formulation (preset paper: absolute PD targets, the paper's
# reward, observation and evaluation). Objective: the final 2000-step cumulative reward, maximised;
# median pruning on the evaluations every 100k steps.
# Widened where the diagnosis (docs/experiments/2026-12-17-paper-formulation-diagnosis.md) says so:
# - learning rate up to 1e-3: with the paper's 1e-6..3e-5 nothing learns within 1M steps;
# - log_std_init 0 (SB3's default, what the `paper` preset uses) beside the paper's -3..-1;
# - n_steps 256, the working configuration's (8 envs, so 2048 transitions an update).
# Fixed, not searched: 256/256 (1024/512 runs 2.4x slower on a CPU core: 790 against 1860 env
# steps/s) and 8 envs. The authors' motion is not shipped: it is read from ../shared/data.
# About 9 CPU-minutes a full 1M-step trial; resumable (rerun the command), and the same command
# with --address auto runs it on a cluster.
name: ppo
kind: hyperparameter
seed: 0
description: "PPO search, the paper's space widened, paper formulation, authors' tuning motion."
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
    n_envs: 8
    hidden_sizes: [256, 256]
  space:
    learning_rate: {choices: [1.0e-6, 3.0e-6, 1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3]}
    n_steps: {choices: [256, 512, 1024, 4096]}
    weight_decay: {choices: [1.0e-5, 1.0e-4]}
    batch_size: {choices: [128, 256, 512]}
    gamma: {choices: [0.9, 0.95]}
    log_std_init: {choices: [-3, -2, -1, 0]}
    n_epochs: {choices: [3, 5, 10]}
  pruner: {kind: median, n_startup_trials: 5, n_warmup_steps: 200000}
