# The paper's PD controller tuning (Tavella et al., Sec. IV-A): kp, kd ~ U[0, bound] for bounds
# 100, 10 and 1, TPE minimising eps_control = eps_pose + eps_vel (per-step means) of retargeting on
# a seeded random reference motion over the 2000-step evaluation protocol.
# 100 trials per sub-sweep (the trial count is ours; the paper does not state it). About 4 min on 2 cores.
name: pd
kind: pd_tuning
seed: 0
description: "PD gain tuning, paper scale: 3 sub-sweeps x 100 TPE trials, 2000-step episodes."
execution:
  num_cpus_per_trial: 1
recordings: best
pd_tuning:
  bounds: [100, 10, 1]
  trials_per_bound: 100
  motion_seed: 0
  steps: 2000
