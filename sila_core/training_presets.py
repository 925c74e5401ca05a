"""Training presets: `paper` (the authors' formulation) and `fast` (what learns quickly here).

Values are plain data so that `TrainConfig.from_preset` can merge overrides into them and a
resolved config round-trips through JSON.
"""

from __future__ import annotations

import copy
from typing import Any

from sila_core.env import EnvConfig

ALGOS: tuple[str, ...] = ("ppo", "sac")
PRESETS: tuple[str, ...] = ("fast", "paper")

# SB3 constructor keyword arguments a config may set (SB3 2.9). SiLa sets policy, env, seed,
# device, verbose and policy_kwargs itself.
SB3_KWARGS: dict[str, frozenset[str]] = {
    "ppo": frozenset(
        "learning_rate n_steps batch_size n_epochs gamma gae_lambda clip_range clip_range_vf normalize_advantage "
        "ent_coef vf_coef max_grad_norm use_sde sde_sample_freq target_kl stats_window_size".split()
    ),
    "sac": frozenset(
        "learning_rate buffer_size learning_starts batch_size tau gamma train_freq gradient_steps "
        "optimize_memory_usage n_steps ent_coef target_update_interval target_entropy use_sde sde_sample_freq "
        "use_sde_at_warmup stats_window_size".split()
    ),
}
# Keys SiLa routes itself: log_std_init (PPO: policy_kwargs; SAC: the log-std head's bias),
# weight_decay (optimizer_kwargs), action_init_gain (orthogonal-init gain of the action-mean
# layer, bias zeroed), ortho_init (PPO), log_std_final and log_std_anneal_steps (PPO: the
# log-std is set from log_std_init to log_std_final, linearly in env steps over
# log_std_anneal_steps, at each rollout start), learning_rate_final and
# learning_rate_anneal_steps (both: learning_rate -> learning_rate_final, linearly in env steps,
# then held), n_critics (SAC), actor_delay_updates and actor_lr_scale (SAC: critic burn-in and a
# slower actor, see training.ResidualSAC), noise_correlation (AR(1) exploration noise,
# training.CorrelatedNoise; PPO needs the per-joint actor for it), joint_critic_arch and
# joint_critic_with_mlp (SAC with the per-joint actor: per-joint critics, joint_policy.PerJointCritic),
# ent_coef_final and ent_coef_anneal_steps (SAC: a fixed ent_coef falls to ent_coef_final,
# linearly in env steps, then holds).
SPECIAL_KEYS: dict[str, frozenset[str]] = {
    "ppo": frozenset({"log_std_init", "weight_decay", "action_init_gain", "ortho_init", "log_std_final",
                      "log_std_anneal_steps", "learning_rate_final", "learning_rate_anneal_steps",
                      "noise_correlation"}),
    "sac": frozenset({
        "log_std_init", "weight_decay", "action_init_gain", "n_critics", "actor_delay_updates", "actor_lr_scale",
        "learning_rate_final", "learning_rate_anneal_steps", "noise_correlation",
        "joint_critic_arch", "joint_critic_with_mlp", "ent_coef_final", "ent_coef_anneal_steps",
    }),
}

# The paper's formulation (authors' code, ../shared/data/README.md): absolute PD targets
# (action + 1 rad), random start phase, 2000-step episodes, no early termination.
_PAPER_ENV = EnvConfig(action_mode="absolute", episode_steps=2000, random_start=True, termination_pose_error=None)

# fast: residual actions around the reference (around the bare reference, action 0 is
# retargeting, so learning starts at the baseline instead of at ~800; the zero point below
# starts it higher still), reference-state initialisation at a random phase, and short
# 500-step training episodes (more distinct start phases per env step). Symmetric residual
# bounds: the authors' letters hold joints at the 0 rad limit 12-36% of the time (B 36%, E
# 33%), where clipped targets turn exploration noise into a one-sided push that the policy
# learns to cancel, and the cancelling bias leaks into the deterministic policy (PPO on B:
# 1974 -> 1958 at 25k steps with clipping, 1969 with symmetric bounds).
#
# The residual's zero point is a proportional correction of the PD lag, not the bare reference
# (feedback_gain 4: action 0 is clip(ref + 4 (ref - q))). Neither algorithm learned that feedback
# from a zero start (PPO left a zero-initialised linear skip of the pose error near 0, see below),
# yet alone it scores A 1967.5, B 1991.0, C 1968.3, D 1967.1, E 1966.2, F 1984.8 (retargeting
# 1906.9, 1974.7, 1920.5, 1910.2, 1918.7, 1956.5); g = 3 and 5 are within 1.5 of g = 4 on every
# letter, g = 8 is 9-23 lower. Learning then adds to it (seed 0, by env steps on a host running
# 2.5x slow, two runs at a time): PPO B 1990.9 -> 1991.6 and E 1966.2 -> 1967.8 at 300k steps,
# where the same preset around the bare reference had 1987.4 and 1962.2. SAC keeps about its
# zero point (5-minute benchmark, README) after a dip at ~20k steps that a lower ent_coef deepens
# (0.003: A 1953.4 and E 1958.9 at 20k, against 1960.8 and 1962.3 at the preset's 0.01).
_FAST_ENV = EnvConfig(action_mode="residual", residual_scale=0.3, episode_steps=500, random_start=True,
                      residual_bounds="symmetric", feedback_gain=4.0)

_PRESETS: dict[tuple[str, str], dict[str, Any]] = {
    ("ppo", "paper"): {
        "hidden_sizes": (1024, 512),
        "n_envs": 2,
        "normalize_observations": True,
        "env": _PAPER_ENV,
        "eval_every": 50_000,
        # The authors' PPO values; log_std_init is SB3's default (their code sets none).
        "algo_params": {"learning_rate": 3e-6, "gamma": 0.95, "n_steps": 4096, "batch_size": 256, "n_epochs": 3},
    },
    ("ppo", "fast"): {
        # Critic 256/256; the actor is one 64/64 MLP shared by the 15 joints, each reading its own
        # tracking inputs (sila_core.joint_policy). Letter D, seed 0, two runs at a time, against
        # a 256/256 MLP actor with the same values: 1927.9 at 140k steps / 133 s and 1950.1 at
        # 380k / 312 s, where the MLP actor's 3 seeds scored 1947.5 (median) after 10 minutes.
        # Tried with it: gamma 0.9, gae_lambda 0.9, 10 epochs (1944.8 at 280k / 297 s: no better
        # per step, slower per second); learning rate 6e-4 (1940.7 at 200k, ~same per step).
        "hidden_sizes": (256, 256),
        "per_joint_actor": (64, 64),
        # 8 envs in one process: one policy forward per 8 env steps (2,236 env steps/s on
        # letter A against 1,395 with 2 envs); n_steps 512 keeps the 4,096-step rollout.
        "n_envs": 8,
        "normalize_observations": True,
        # One normalising scale per tracking channel, shared by the 15 joints, as the actor's
        # weights are (TrainConfig.pool_joint_scales). Per-input scales made the shared actor's
        # pose-error gain 1.6-22 action units per rad across joints on letter E. Seed 0, two runs
        # at a time, with the learning-rate decay below: E 1960.0 at 596 s (1958.9-1959.2 for
        # three seeds without pooling), F 1978.2 at 361 s and 1977.3 at 594 s (1976.4 without).
        "pool_joint_scales": True,
        "env": _FAST_ENV,
        # The 46 "tracking" inputs instead of the 181 "reference" ones (env observation + the
        # reference vectors). Letter A, seed 0, two runs at a time: "reference" with the
        # train_reward below at k_velocity 0.01 / w 0.5 wandered 1923-1950 after 200k steps
        # (1935.0 at 200k); "tracking" with the same reward 1948.5 at 220k, then flat (1947.2
        # at 570 s); "tracking" with the paper's reward rose slower but went on, 1956.7 at 599 s.
        "policy_features": "tracking",
        "eval_every": 20_000,
        # Exploration noise makes the joint velocities jitter; at the paper's k_velocity 0.1 the
        # velocity term is then ~0 whatever the action, so the policy learns pose at the cost of
        # velocity (letter A, 4-step action repeat: velocity sum 65.8 -> 44.7 in 200k steps
        # while pose rose). A softer velocity term keeps it visible. How soft matters on letter
        # D (retargeting 1910.2), "tracking" inputs: with the paper's reward the score first
        # passed retargeting at 113 s and reached 1937.9 at 413 s; with k_velocity 0.03 and
        # weight 0.15 (this preset) 1948.0 at 413 s.
        "train_reward": {"k_velocity": 0.03, "w_velocity": 0.15},
        # ... and its velocity term from the mean velocities over 8 control steps (33 ms), not the
        # instantaneous ones (sila_core.train_reward). Under white exploration noise the
        # instantaneous term penalises feedback on the pose error, which turns the noise into
        # velocity error, so PPO learned little feedback: fitted to its residuals on letter B, its
        # pose-error gain was 0.1-0.24 for most joints, where the linear controller
        # ref + k (ref - q) scores 1985.6 at k = 1 and 1991.0 at k = 4. Seed 0, two runs at a time,
        # score at 100k steps / ~390 s / the 10-minute mark, half-gaps B 1987.35, E 1959.4:
        #   instantaneous (before)   B 1985.5 (101 s) / 1984.2 / 1984.7 (3-seed median 1984.7);
        #                            E 1959.8 at 10 minutes (3-seed median 1959.9)
        #   8-step window (preset)   B 1985.2 / 1987.6 / 1987.5; E 1948.2 / 1962.7 / 1962.1
        #   16-step window           B 1986.9 at 280k / 1987.7 / 1987.4; E 1961.3 at 260k / 1961.7 / 1962.4
        "train_velocity_window": 8,
        # Exploration std e^-1 = 0.37 of the action unit (0.11 rad) with the per-joint actor.
        # Letter D, seed 0, two runs at a time, score at ~100k steps / the best by ~380 s:
        #   log-std -2.0   1920.9 / 1950.1 (still rising slowly)
        #   log-std -1.5   1927.8 / 1952.4
        #   log-std -1.0   1941.0 / 1957.6, flat at 1956.9-1957.6 from 290 s to 380 s (preset)
        #   log-std -0.5   1956.7 at 91 s, then down to 1935.2 at 272 s (the velocity term fell)
        # Otherwise the NOTES prototype's values, with a short horizon (gamma 0.95 ~ 20 steps).
        # Tried and worse (MLP actor, log-std -2), letter
        # A unless said: log-std -3.5 (1465 at 50k: collapses); gSDE, log-std -5 (1755 at 100k);
        # target_kl 0.005 (B: 1952 at 50k); a 10-rollout value-net warm-up before any policy
        # update (B: 1974 at 25k, then 1960 at 100k); 2- or 4-step action repeat (1912 / 1895 at
        # 200k); lr 1e-3 with n_steps 512 (1477 at 15k); 8-step action repeat (1856 at 60k).
        # The learning rate falls from 3e-4 to 3e-5 over the first 500k env steps (~7 minutes
        # here), then holds: at a fixed rate the score peaked and slid (letter E, seed 0: 1959.8
        # at 338 s, 1958.2 at 595 s). Letter E, seed 0, two runs at a time, with the decay:
        # 1958.6-1959.3 at every evaluation from 320 s to 580 s, 1959.2 at 580 s. With the decay and
        # the paper's reward for training: 1959.5 at 316 s, then down to 1942.1-1952.2 (the
        # velocity term falls whatever the rate: that slide is not the optimiser's). With pooling on,
        # 1e-3 -> 1e-4 over the same 500k steps (seed 0, 10 minutes): F 1978.8 and B 1988.3, above
        # their half-gaps where this preset's 3-seed medians are 1977.1 and 1984.7, but E 1959.0
        # against 1959.9 (half-gap 1959.4); not adopted until it holds over seeds on all six letters.
        # Also tried, seed 0, 10 minutes, two runs at a time (half-gaps: B 1987.4, E 1959.4, F 1978.3):
        #   gamma 0.98 (with the skip below)            F 1979.1 at 351 s, 1978.0 at 591 s (3-seed median 1977.1)
        #   gamma 0.98 (without it)                     B 1985.1 at 599 s, flat from 126 s (median 1984.7);
        #                                               E 1960.1 at 585 s (median 1959.9)
        #   gamma 0.98, learning rate 6e-4 -> 6e-5      B 1987.7 at 597 s (median 1984.7); E 1959.3 at 158 s,
        #                                               then down to 1957.9 at 404 s; F 1977.3 at 348 s, 1976.3 at 506 s
        #   learning rate 1e-3 -> 3e-5                   B 1987.3 at 587 s (half-gap 1987.35); E 1958.5 at 586 s;
        #                                               F 1977.7 at 302 s (stopped)
        #   learning rate 1e-3 -> 1e-4 with the 8-step window, by env steps (a 3x slow host), 300k / 420k / 500k:
        #                                               B 1985.7 / 1988.1 / 1988.1 (this preset 1987.4 / 1987.6 / 1987.2);
        #                                               E 1961.4 / 1961.9 / 1961.8 (this preset 1962.2 / 1962.5 / 1962.5)
        #   log-std -1 -> -3 over 400k steps            B 1984.4 at 267 s, E 1956.6 at 285 s (stopped)
        #   the same on the paper's reward              B 1985.2 at 280 s, E 1956.2 at 250 s (stopped)
        #   AR(1) exploration noise, correlation 0.9     B 1975.9 at 40k steps, 1918.0 at 160k, 1970.5 at 260k
        #   a linear skip from each joint's 3 normalised channels to its action (zero-initialised, in the
        #   per-joint head): PPO left its pose-error weight near 0 (|w| <= 0.025 after 600k steps, where the
        #   linear controller's gain is 0.3 on F and 0.9 on E in those units: 10 per rad times the pooled
        #   pose-error std, 0.031 and 0.094 rad); E 1959.8 and F 1977.6 at 10 minutes, as without it.
        "algo_params": {
            "learning_rate": 3e-4, "gamma": 0.95, "n_steps": 512, "batch_size": 256, "n_epochs": 5,
            "log_std_init": -1.0, "learning_rate_final": 3e-5, "learning_rate_anneal_steps": 500_000,
        },
    },
    ("sac", "paper"): {
        # The paper gives no SAC values; its network and formulation with SB3's SAC, except
        # train_freq/gradient_steps, since SB3's defaults run ~26 steps/s at 1024/512 on a CPU.
        "hidden_sizes": (1024, 512),
        "n_envs": 2,
        "normalize_observations": True,
        "env": _PAPER_ENV,
        "eval_every": 50_000,
        "algo_params": {
            "learning_rate": 3e-4, "gamma": 0.95, "batch_size": 256, "buffer_size": 1_000_000,
            "learning_starts": 10_000, "train_freq": 64, "gradient_steps": 8,
        },
    },
    ("sac", "fast"): {
        # What made residual SAC learn: a fixed entropy coefficient. With SB3's "auto" the
        # coefficient starts at 1.0, far above the per-step reward differences actions make
        # (~0.01), and tuning it toward the target entropy raises the noise: the training return
        # fell from 1611 to 1504 per 2000 steps between 20k and 40k steps and the deterministic
        # score stayed at retargeting (letter A, retargeting 1906.9: 1902-1906 at 20k-100k, with
        # target entropy -30 or with the shaped train_reward). Letter A, seed 0, deterministic
        # score at 40k / 80k steps, two runs at a time on the 2 cores:
        #   ent_coef 1e-4, 4 updates per 64 transitions          1913.8 / (1908.8 at 60k)
        #   ent_coef 1e-3, 8 updates                             1922.1 / (1919.6 at 60k)
        #   ent_coef 1e-3, 8 updates, + PPO's train_reward       1925.2 / 1935.7
        #   ent_coef 3e-3, 8 updates, + train_reward             1930.7 / 1943.0 (B: 1980.8 / 1982.6,
        #                                                         retargeting 1974.7)
        #   ent_coef 1e-2, 8 updates, + train_reward (preset)    1934.1 / 1944.4
        # Earlier, with "auto": SB3 defaults + residual 0.3 + 1/8 updates per step 1862-1885 at
        # 10k-30k; reference features, reward centring, a 500-update critic burn-in, residual
        # scale 0.1 and the actor at 0.3x the critic's rate each removed an early decline.
        # Then the inputs and the net (letter A, seed 0, score at ~120k steps / at the 10-minute
        # mark, two runs at a time): 256/256 on the 181 "reference" inputs, the preset above,
        # 1948.8 at 140k (only 160k steps in 10 min: an update took 28 ms); 128/128, same
        # inputs, 1949.1 at 120k, 650 s; 128/128 on the 46 "tracking" inputs 1943.2 / 1944.7
        # (scale 0.1); the same with residual scale 0.3 1945.8 / 1955.6 at 280k (592 s).
        # Scale 0.1 also caps the policy: a linear feedback ref + 3(ref - q) with its residual
        # clipped to 0.1 rad scores 1958.6 on E, below E's half-gap (1959.4); unclipped 1966.0.
        # Tried after: a per-joint actor (one 64/64 MLP shared by the joints, as PPO's) with the
        # 128/128 critics, letter D seed 0. Per step it learns faster (1933.4 at 40k steps and
        # 1945.8 at 80k, against 1916.3 at 40k and 1944.4 at 160k), but an update costs 18.0 ms
        # at batch 256 against 10.6 ms: 280 env steps/s and 1945.8 after 10 minutes, where this
        # preset's median was 1947.8. Batch 128 (11.3 ms) fell back from 1936.7 at 100k to
        # 1932.9 at 130k. The log-std head's bias at -1.5 instead of -3: 1918.8 at 80k.
        # Later, letter D seed 0, two runs at a time, against this preset's 1916.3 at 40k, 1940.0 at 120k
        # and 1946.3 at 200k / 574 s: the per-joint actor with pool_joint_scales and a zero-initialised
        # linear skip per joint 1939.6 at 40k, then flat (1943.1 at 542 s, 245 env steps/s); n-step returns
        # (SB3's n_steps 5) 1911.0 at 40k, 1918.6 at 100k; ent_coef 0.002 1907.8 at 40k, 1919.2 at 120k;
        # ent_coef 0.03 1919.4 at 40k, 1935.0 at 200k.
        # Then, on the paper's reward (below), the per-joint actor with pooled scales and 8 envs in the
        # process, 8 updates per 64 transitions as before (preset). Seed 0, two runs at a time, score at
        # 40k / 60k steps / the 10-minute mark (half-gaps D 1955.1, E 1959.4):
        #   2 envs, MLP actor (before)                      D 1922.1 / - / 1950.8 (3-seed median 1949.9)
        #   8 envs, MLP actor                               D 1922.3 / 1937.6 / 1950.0 (320k steps, 530/s)
        #   8 envs, per-joint actor (preset)                D 1951.6 / 1954.7 / 1954.0-1956.0 from 370 s
        #                                                   (240k steps, 385/s); E 1951.8 / 1956.3 / 1957.5 at 517 s
        #   the same, learning rate 3e-4 -> 3e-5 over 250k  D 1951.5 / 1954.3 / 1955.8 at 470 s
        #   the same, 4 updates per 64 transitions          E 1942.8 / 1952.1 / 1955.0 at 256 s (600/s)
        #   the same, learning rate 6e-4                    E 1952.9 / 1953.8 / 1954.7 at 247 s
        # where the preset had E 1956.1 at 209 s.
        "hidden_sizes": (128, 128),  # the critics
        "per_joint_actor": (64, 64),
        "n_envs": 8,
        "normalize_observations": True,
        "pool_joint_scales": True,
        "env": _FAST_ENV,
        "policy_features": "tracking",
        "reward_offset": 1.0,
        # SAC trains on the paper's reward. Its shaped train_reward (k_velocity 0.01, weight 0.5 where
        # the paper has 0.1 and 0.05) traded pose for velocity: on letter D (seed 0, 10 minutes) it
        # scored 1929.3 on itself against 1925.8 for the linear controller ref + 1.5 (ref - q), but
        # 1946.2 on the paper's reward against that controller's 1958.8. Letter D, seed 0, two runs
        # at a time, score at 40k / 120k steps / the 10-minute mark:
        #   k_velocity 0.01, weight 0.5 (before)   1916.3 / 1940.0 / 1946.3 (3-seed median 1947.8)
        #   k_velocity 0.03, weight 0.15 (PPO's)   1920.7 / 1945.6 / 1951.7
        #   the paper's reward (preset)            1922.1 / 1948.7 / 1950.8 (1951.1 at 530 s)
        # SAC's exploration noise starts small (log-std -3), so the velocity jitter that made PPO
        # need a softer velocity term does not arise.
        # Its velocity term is still measured over 8 control steps (33 ms), as PPO's is
        # (sila_core.train_reward): SAC's gap on letter B is also velocity (velocity sum 96.9 of
        # 111.1 against pose 1108.4 of 1111.1, seed 0). Seed 0, two runs at a time, score at 20k
        # steps / ~310 s / the 10-minute mark (half-gaps B 1987.35, E 1959.35):
        #   instantaneous (before)        B 1980.6 / - / 1983.1 (3-seed median 1983.3); E 1940.8 / - / 1957.5
        #   8-step window (preset)        B 1982.7 / 1985.0 / 1985.2; E 1942.9 / 1958.7 / 1958.6
        #   16-step window                B 1981.5 / 1984.6 / 1984.3; E 1942.4 / 1958.9 / 1958.7
        #   8-step window + PPO's k_velocity 0.03 / weight 0.15
        #                                 B 1982.1 / 1984.3 / 1985.0; E 1937.1 / 1959.0 / 1959.0
        #   8-step window, 16 updates per 64 transitions (330 env steps/s)
        #                                 B 1984.4 / 1984.9 at 100k, 302 s / 1985.3; E 1952.0 / 1958.1 / 1958.6
        # Tried after, seed 0, two runs at a time, by env steps (the host ran ~3x slower that day:
        # 180 env steps/s for this preset). Score at 80k / 140k / 200k steps:
        #   preset                                    B 1984.12 / 1984.61 / 1984.90; E 1957.13 / 1958.25 / 1958.41 (180k)
        #   per-joint critics 64/64, no MLP part      B 1984.03 / - / - (1984.09 at 100k), 1.6x the update cost
        #   gamma 0.9                                 B 1984.21 at 80k
        #   ent_coef 0.01 -> 0.001 over 150k steps    B 1985.39 / 1987.37 / 1986.76; E 1956.68 / 1956.14 / 1953.01
        #   ent_coef 0.01 -> 0.0001 over 150k         B 1985.42 / 1987.19 / 1986.24 (180k)
        #   ent_coef 0.01 -> 0.004 over 100k, held    E 1956.68 / 1957.45 / 1957.95 (180k)
        # A smaller coefficient lifts B's velocity term (98.5 -> 101.0) but costs E pose (1089.2 -> 1088.3
        # at 140k, 1085.3 at 0.001); no single schedule helped both, so the coefficient stays fixed.
        "train_velocity_window": 8,
        "eval_every": 20_000,
        "algo_params": {
            "learning_rate": 3e-4, "gamma": 0.95, "batch_size": 256, "buffer_size": 300_000,
            # One gradient step per 8 transitions (8 envs x 8 steps, 8 updates); see
            # benchmarks/sac_speed.py for env steps/s against SB3's defaults at 1024/512.
            "learning_starts": 2_000, "train_freq": 8, "gradient_steps": 8, "ent_coef": 0.01,
            "action_init_gain": 0.01, "log_std_init": -3.0, "actor_delay_updates": 500, "actor_lr_scale": 0.3,
        },
    },
}


def preset_values(algo: str, preset: str) -> dict[str, Any]:
    """The preset as a plain dict of TrainConfig fields (env as a dict)."""
    v = copy.deepcopy(_PRESETS[(algo, preset)])
    v["env"] = v["env"].to_dict()
    v["algo"] = algo
    v["preset"] = preset
    return v
