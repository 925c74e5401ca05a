# Quick PD tuning: the three sub-sweeps of sweeps/pd.yaml with 8 trials each and 500-step episodes.
# About a minute on 2 cores.
name: pd-quick
kind: pd_tuning
seed: 0
execution:
  num_cpus_per_trial: 1
pd_tuning:
  bounds: [100, 10, 1]
  trials_per_bound: 8
  motion_seed: 0
  steps: 500
