"""The imitation env (gymnasium), its config and its reward, and the registered formulations.

Two ids, each with its formulation as its defaults (`gymnasium.make(id, motion=...)`):
    SiLa/HandImitationPaper-v2     the paper's: absolute PD targets (action + 1 rad), random
                                   start phase, 2000-step episodes, no early termination
    SiLa/HandImitationResidual-v2  residual PD targets around clip(ref + 4 (ref - q)),
                                   symmetric 0.3 rad bounds, 500-step episodes, random start
Both have the hand's self-collision on. The -v1 ids are the same formulations with the fingers
free to pass through each other, as SiLa simulated before.
"""

import gymnasium as gym

from sila_core.env.config import ACTION_MODES, RESIDUAL_BOUNDS, EnvConfig
from sila_core.env.imitation import (
    MAX_OBS_VELOCITY,
    NUM_LINKS,
    OBS_HIGH,
    OBS_LOW,
    OBS_SIZE,
    Controller,
    ImitationEnv,
    ReferenceState,
)
from sila_core.env.reward import TERMS, RewardConfig, RewardTerms
from sila_core.sim import SimConfig

PAPER_ENV_ID = "SiLa/HandImitationPaper-v2"
RESIDUAL_ENV_ID = "SiLa/HandImitationResidual-v2"
_NO_CONTACT = SimConfig(self_collision=False)
ENV_CONFIGS: dict[str, EnvConfig] = {
    PAPER_ENV_ID: EnvConfig(),
    RESIDUAL_ENV_ID: EnvConfig.residual(),
    "SiLa/HandImitationPaper-v1": EnvConfig(sim=_NO_CONTACT),
    "SiLa/HandImitationResidual-v1": EnvConfig.residual(sim=_NO_CONTACT),
}


def register() -> None:
    for env_id, config in ENV_CONFIGS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="sila_core.env.imitation:ImitationEnv", kwargs={"config": config})


register()

__all__ = [
    "ACTION_MODES",
    "ENV_CONFIGS",
    "MAX_OBS_VELOCITY",
    "NUM_LINKS",
    "OBS_HIGH",
    "OBS_LOW",
    "OBS_SIZE",
    "PAPER_ENV_ID",
    "RESIDUAL_BOUNDS",
    "RESIDUAL_ENV_ID",
    "TERMS",
    "Controller",
    "EnvConfig",
    "ImitationEnv",
    "ReferenceState",
    "RewardConfig",
    "RewardTerms",
    "register",
]
