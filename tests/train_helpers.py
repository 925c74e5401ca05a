"""Small training configurations shared by the learning tests."""

from __future__ import annotations

from sila_core.learning import TrainConfig


def tiny(algo: str = "ppo", **over) -> TrainConfig:
    """A few-seconds configuration: one env, 32/32 MLP, 200-step evaluations."""
    params = {"n_steps": 256, "batch_size": 64, "n_epochs": 2} if algo == "ppo" else {
        "learning_starts": 100, "batch_size": 64, "train_freq": 16, "gradient_steps": 2, "buffer_size": 10_000}
    params.update(over.pop("algo_params", {}))
    base = {"total_steps": 1024, "n_envs": 1, "eval_every": 512, "eval_steps": 200, "hidden_sizes": (32, 32),
            "env": {"episode_steps": 200}}
    if algo == "sac":
        # SB3's step: the preset's compiled one compiles for 10-30 s per network shape, and
        # tests/test_sac_update.py and tests/test_joint_policy.py train through it. One process:
        # the overlapped schedule with an env worker is tested in tests/test_sac_update.py.
        base.update(compiled_update=False, overlap_updates=False, env_workers=0)
    base.update(over)
    return TrainConfig.from_preset(algo, "fast", algo_params=params, **base)
