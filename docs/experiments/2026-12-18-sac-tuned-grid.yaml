# SAC `paper-tuned` on the Table II grid within one sitting: letters A-F x seeds 0-2 at 400k env
# steps (the 2M of sweeps/letters-tuned.yaml is about 18 x 40 CPU-minutes), evaluated every 50k,
# plus retargeting per letter. Resumable:
# sila-orchestrate sweep docs/experiments/2026-12-18-sac-tuned-grid.yaml --max-concurrent 2
name: letters-sac-tuned-400k
kind: grid
seed: 0
description: "Table II grid, SAC paper-tuned for 400k steps, paper formulation, authors' motions."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [A, B, C, D, E, F]
  motions: ../../../shared/data/deepmimic_motions
  seeds: [0, 1, 2]
  algos: [sac]
  retargeting: true
  eval_steps: 2000
  train:
    sac: {preset: paper-tuned, total_steps: 400000, eval_every: 50000}
