# The paper's Table II experiment: letters A-F x seeds 0-9 x {PPO, SAC} with fixed hyperparameters
# (the presets' paper values), plus retargeting per letter, on the authors' motions (../shared/data).
# PPO's 50M steps are the paper's (NOTES: ~580 steps/s here, so ~24 CPU-hours a run); the paper gives
# no SAC budget, 5M is ours. 126 trials: a cluster job (cluster.yaml, --address auto).
name: letters
kind: grid
seed: 0
description: "Table II: 6 letters x 10 seeds x {PPO, SAC}, paper formulation, authors' motions."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B, C, D, E, F]
  motions: ../../shared/data/deepmimic_motions
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  algos: [ppo, sac]
  retargeting: true
  eval_steps: 2000
  train:
    ppo: {preset: paper, total_steps: 50000000, eval_every: 500000, n_envs: 1}
    sac: {preset: paper, total_steps: 5000000, eval_every: 100000, n_envs: 1}
