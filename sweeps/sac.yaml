# SAC hyperparameter search on the authors' tuning motion, in the paper's formulation (preset paper:
# absolute PD targets, the paper's reward, observation and evaluation). The paper tunes PPO only and
# gives no SAC space; this space and the budget are ours. Objective: the final 2000-step cumulative
# reward, maximised; successive halving on the evaluations every 50k steps.
# - ent_coef fixed in 1e-3..3e-2: SB3's "auto" starts at 1.0 and does not learn here within 150k
#   steps (docs/results.md, "SAC with SB3's defaults");
# - train_freq x gradient_steps: 1 update per 32 to 128 transitions (8 envs) at batch 128-256, the
#   range where a 2M-step run takes at most about an hour of one core (1 per 16 at batch 512 ran
#   170 env steps/s here, over 3 hours a run).
# Fixed, not searched: 256/256 and 8 envs (the PPO search's), and the phase on a Fourier basis
# (`paper-tuned` PPO's inputs, docs/presets.md). Trials are short, 300k steps: SAC's curve rises
# early, and the search picks what learns fastest. Resumable (rerun the command); the same command
# with --address auto runs it on a cluster.
name: sac
kind: hyperparameter
seed: 0
description: "SAC search, our space, paper formulation, authors' tuning motion."
execution:
  num_cpus_per_trial: 1
hyperparameter:
  algo: sac
  motion: ../../shared/data/deepmimic_motions/tuning_motion.txt
  trials: 40
  seeds: [0]
  train:
    preset: paper
    total_steps: 300000
    eval_every: 50000
    n_envs: 8
    hidden_sizes: [256, 256]
    overrides: {policy_features: phase_fourier}
  space:
    learning_rate: {low: 1.0e-4, high: 1.0e-3, log: true}
    ent_coef: {low: 1.0e-3, high: 3.0e-2, log: true}
    batch_size: {choices: [128, 256]}
    gamma: {choices: [0.9, 0.95]}
    tau: {choices: [0.005, 0.01, 0.02]}
    train_freq: {choices: [32, 64]}
    gradient_steps: {choices: [4, 8]}
    log_std_init: {choices: [-3, -2, -1]}
  pruner: {kind: successive_halving, min_resource: 2, reduction_factor: 3}
