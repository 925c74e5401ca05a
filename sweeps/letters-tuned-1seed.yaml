# A one-sitting look at sweeps/letters-tuned.yaml on 2 cores: one seed, 1M steps (6 runs x ~9
# CPU-minutes). The target itself (3 seeds, 2M steps) is letters-tuned.yaml.
name: letters-tuned-1seed
kind: grid
seed: 0
description: "Table II, one seed: 6 letters x PPO paper-tuned (1M steps), paper formulation, authors' motions."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B, C, D, E, F]
  motions: ../../shared/data/deepmimic_motions
  seeds: [0]
  algos: [ppo]
  retargeting: true
  eval_steps: 2000
  train:
    ppo: {preset: paper-tuned, total_steps: 1000000, eval_every: 100000}
