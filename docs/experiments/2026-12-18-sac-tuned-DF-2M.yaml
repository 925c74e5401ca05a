# SAC `paper-tuned` at the full 2M env steps of sweeps/letters-tuned.yaml on the two letters whose
# 400k median (docs/experiments/2026-12-18-sac-tuned-grid.yaml) was still below the paper's SAC mean:
# D and F x seeds 0-2, evaluated every 100k, plus retargeting per letter. The training section is
# sweeps/letters-tuned.yaml's SAC section (a test checks this). About 6 x 35 CPU-minutes. Resumable:
# sila-orchestrate sweep docs/experiments/2026-12-18-sac-tuned-DF-2M.yaml --max-concurrent 2
name: letters-sac-tuned-DF-2M
kind: grid
seed: 0
description: "Table II, letters D and F, SAC paper-tuned for 2M steps, paper formulation, authors' motions."
execution:
  num_cpus_per_trial: 1
grid:
  letters: [D, F]
  motions: ../../../shared/data/deepmimic_motions
  seeds: [0, 1, 2]
  algos: [sac]
  retargeting: true
  eval_steps: 2000
  train:
    sac: {preset: paper-tuned, total_steps: 2000000, eval_every: 100000}
