# Quick Table II: SiLa's shipped letters A and B x seeds 0-1 x {PPO, SAC}, 2048 training steps each
# with 32x32 nets and 256-step evaluations, plus retargeting per letter. 10 trials, about 2 min on 2 cores.
name: letters-quick
kind: grid
seed: 0
description: "Table II, quick: letters A, B x seeds 0, 1 x {PPO, SAC}, 2048 steps."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B]
  motions: shipped
  seeds: [0, 1]
  algos: [ppo, sac]
  retargeting: true
  eval_steps: 256
  train:
    ppo: {preset: fast, total_steps: 2048, eval_every: 1024, n_envs: 1, hidden_sizes: [32, 32],
          algo_params: {n_steps: 512, batch_size: 128, n_epochs: 3}}
    sac: {preset: fast, total_steps: 2048, eval_every: 1024, n_envs: 1, hidden_sizes: [32, 32],
          algo_params: {learning_starts: 256, buffer_size: 10000}}
