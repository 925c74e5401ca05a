# Quick PD tuning: the three sub-sweeps of sweeps/pd.yaml with 8 trials each (same 2000-step protocol).
# About 30 s on 2 cores.
name: pd-quick
kind: pd_tuning
seed: 0
description: "PD gain tuning, quick: 3 sub-sweeps x 8 TPE trials, 2000-step episodes."
execution:
  num_cpus_per_trial: 1
pd_tuning:
  bounds: [100, 10, 1]
  trials_per_bound: 8
  motion_seed: 0
  steps: 2000
