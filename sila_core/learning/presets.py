"""Training presets: each is the `TrainConfig` defaults with the fields below replaced.

`fast` PPO is the defaults themselves. Why each value was chosen: docs/presets.md.
"""

from __future__ import annotations

from typing import Any

from sila_core.env import EnvConfig
from sila_core.learning.motion_mix import MotionMix

# The paper's formulation: absolute PD targets, the env's observation, an MLP, the paper's reward.
_PAPER_COMMON: dict[str, Any] = {
    "hidden_sizes": (1024, 512),  # the authors' pi/vf sizes
    "per_joint_actor": None,
    "n_envs": 2,
    "normalize_observations": True,
    "pool_joint_scales": False,
    "policy_features": "none",
    "train_reward": None,
    "train_velocity_window": 1,
    "env": EnvConfig(),  # absolute targets, random start, 2000-step episodes
    "eval_every": 50_000,
    "async_rollouts": False,  # SB3's PPO as the paper ran it
}

# Both `paper-tuned` presets (docs/presets.md): 256/256 and 8 envs, which both searches held fixed,
# and the observation with its phase also on a Fourier basis, which the SAC search held fixed: from
# the scalar phase alone the PPO policy learned a feedback law of the state that ignores the phase.
_PAPER_TUNED_COMMON: dict[str, Any] = {
    **_PAPER_COMMON,
    "hidden_sizes": (256, 256),
    "n_envs": 8,
    "policy_features": "phase_fourier",
}

PRESET_VALUES: dict[tuple[str, str], dict[str, Any]] = {
    ("ppo", "fast"): {},  # the TrainConfig defaults
    ("ppo", "paper"): {
        **_PAPER_COMMON,
        "activation": "tanh",  # SB3's PPO default
        # The authors' PPO values; log_std_init is SB3's default (their code sets none).
        "algo_params": {"learning_rate": 3e-6, "gamma": 0.95, "n_steps": 4096, "batch_size": 256, "n_epochs": 3},
    },
    # The paper's formulation with the values the PPO search found (sweeps/ppo.yaml, best trial on the
    # authors' tuning motion).
    ("ppo", "paper-tuned"): {
        **_PAPER_TUNED_COMMON,
        "activation": "tanh",
        # The rate falls linearly to a tenth over the 2M steps of Table II: at a constant 3e-4, 2 of
        # 18 runs collapsed near the end (docs/presets.md).
        "algo_params": {"learning_rate": 3e-4, "n_steps": 512, "batch_size": 512, "n_epochs": 5, "gamma": 0.95,
                        "log_std_init": -1.0, "weight_decay": 1e-4,
                        "learning_rate_final": 3e-5, "learning_rate_anneal_steps": 2_000_000},
    },
    ("sac", "paper"): {
        **_PAPER_COMMON,
        # The paper gives no SAC values: SB3's SAC, except 8 updates per 64 transitions (SB3's
        # 1 per transition runs ~26 env steps/s at 1024/512 on a CPU).
        "algo_params": {
            "learning_rate": 3e-4, "gamma": 0.95, "batch_size": 256, "buffer_size": 1_000_000,
            "learning_starts": 10_000, "train_freq": 64, "gradient_steps": 8,
        },
    },
    # The paper's formulation with the SAC search's best trial (sweeps/sac.yaml, authors' tuning motion).
    ("sac", "paper-tuned"): {
        **_PAPER_TUNED_COMMON,
        "algo_params": {
            "learning_rate": 7.3e-4, "gamma": 0.9, "batch_size": 256, "buffer_size": 1_000_000,
            "learning_starts": 10_000, "train_freq": 32, "gradient_steps": 8,  # 1 update per 32 transitions
            "ent_coef": 6.4e-3, "tau": 0.02, "log_std_init": -3.0,
        },
    },
    ("sac", "fast"): {
        "hidden_sizes": (64, 64),  # the critics
        "per_joint_actor": (32, 32),
        # The gradient steps run while one env worker steps the envs (docs/presets.md).
        "env_workers": 1,
        "overlap_updates": True,
        "reward_offset": 1.0,  # centred rewards for the critics
        "train_reward": None,  # the paper's reward, with the 8-step velocity window
        "algo_params": {
            "learning_rate": 3e-4, "gamma": 0.95, "batch_size": 256, "buffer_size": 300_000,
            "learning_starts": 2_000, "train_freq": 8, "gradient_steps": 8,  # 1 update per 8 transitions
            "ent_coef": 0.01,  # fixed: SB3's "auto" starts at 1.0, far above the reward differences
            "action_init_gain": 0.01, "log_std_init": -3.0,  # start at the zero point, small noise
            "actor_delay_updates": 500, "actor_lr_scale": 0.3,  # critic burn-in, slower actor
        },
        "compiled_update": True,  # SB3's gradient step, compiled (sila_core.learning.sac_update)
    },
}


# One policy for every word: `fast` on a mix of words, strings and curves at 2-8 letters/s, with
# inputs that do not identify the motion.
_SPELL: dict[str, Any] = {"policy_features": "tracking_no_phase", "motion_mix": MotionMix(), "eval_every": 50_000}
# The spelling policy was trained with `fast` PPO's earlier learner and SB3's synchronous loop; its
# preset keeps both.
PRESET_VALUES[("ppo", "spell")] = {**_SPELL, "activation": "tanh", "per_joint_actor": (64, 64), "hidden_sizes": (256, 256),
                                   "async_rollouts": False}
PRESET_VALUES[("sac", "spell")] = {**PRESET_VALUES[("sac", "fast")], **_SPELL}

