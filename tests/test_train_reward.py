"""WindowedVelocityReward: the training reward's velocity term over a window of control steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sila_core.env import EnvConfig, ImitationEnv
from sila_core.errors import ConfigError
from sila_core.learning import TrainConfig
from sila_core.learning.algorithms import local_vec_env
from sila_core.learning.train_reward import WindowedVelocityReward
from sila_core.motion import load_motion, random_motion


def rollout(motion, window: int, gain: float, noise: float, steps: int, seed: int = 0) -> tuple[float, float]:
    """(wrapped reward sum, env reward sum) for the PD target ref + gain (ref - q) + white noise."""
    env = WindowedVelocityReward(ImitationEnv(motion, EnvConfig(action_mode="absolute", episode_steps=steps)), window)
    rng = np.random.default_rng(seed)
    try:
        env.reset(seed=0, options={"start_time": 0.0})
        wrapped = plain = 0.0
        for _ in range(steps):
            base = env.unwrapped
            ref = base.reference_target()
            target = ref + gain * (ref - base.state.angles) + noise * rng.standard_normal(15)
            _, reward, _, _, _ = env.step(np.clip(target, 0.0, 2.0) - 1.0)  # absolute: target = action + 1
            wrapped += reward
            plain += base.last_terms.total  # the env's own reward for the same step
    finally:
        env.close()
    return wrapped, plain


def test_without_noise_the_windowed_reward_is_close_to_the_env_reward() -> None:
    wrapped, plain = rollout(random_motion(0), window=8, gain=0.0, noise=0.0, steps=400)
    assert abs(wrapped - plain) < 0.01 * plain, (wrapped, plain)


def test_under_white_noise_the_window_keeps_the_velocity_term_informative() -> None:
    motion = random_motion(1)
    wrapped, plain = rollout(motion, window=8, gain=0.0, noise=0.03, steps=400)
    # Instantaneous velocities jitter: the plain velocity term is ~0; the window's is not.
    assert wrapped - plain > 0.3 * 400 * 0.05 / 0.9, (wrapped, plain)


def test_on_letter_b_the_window_ranks_feedback_as_the_noiseless_score_does(authors_motion_dir: Path) -> None:
    # Measured (module docstring): instantaneous 942.6 at k=0, 943.7 at k=4; 8-step window 978.2, 991.5.
    motion = load_motion(authors_motion_dir / "B.txt")
    k0 = [rollout(motion, 8, 0.0, 0.03, 1000, seed) for seed in (0, 1)]
    k4 = [rollout(motion, 8, 4.0, 0.03, 1000, seed) for seed in (0, 1)]
    windowed_gain = np.mean([r[0] for r in k4]) - np.mean([r[0] for r in k0])
    plain_gain = np.mean([r[1] for r in k4]) - np.mean([r[1] for r in k0])
    assert windowed_gain > 5.0 and windowed_gain > plain_gain + 5.0, (windowed_gain, plain_gain)


def test_the_training_envs_carry_the_wrapper_only_when_asked() -> None:
    motion = random_motion(2)
    for window, wrapped in ((1, False), (8, True)):
        cfg = TrainConfig.from_preset("ppo", "fast", n_envs=1, train_velocity_window=window)
        venv = local_vec_env(cfg, motion)
        try:
            env, found = venv.venv.envs[0], False
            while hasattr(env, "env"):
                found |= isinstance(env, WindowedVelocityReward)
                env = env.env
            assert found is wrapped
        finally:
            venv.close()


def test_the_window_round_trips_and_bad_values_are_refused() -> None:
    cfg = TrainConfig.from_preset("sac", "fast", train_velocity_window=8)
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ConfigError, match="train_velocity_window"):
        TrainConfig.from_preset("ppo", "fast", train_velocity_window=0)
    with pytest.raises(ConfigError, match="velocity window"):
        WindowedVelocityReward(ImitationEnv(random_motion(0)), 0)


def test_the_windowed_term_is_numpys_formula_to_the_last_bit() -> None:
    window = 8
    env = WindowedVelocityReward(ImitationEnv(random_motion(3), EnvConfig(episode_steps=60)), window)
    base, rng = env.unwrapped, np.random.default_rng(1)
    k, dt = float(base.config.reward.k_velocity), base.dt
    try:
        for episode in range(2):
            env.reset(seed=episode)
            history = [(base.work_view("q").copy(), base.work_view("ref_pose").copy())]
            for _ in range(60):
                _, _, _, _, info = env.step(rng.uniform(-1, 1, 15).astype(np.float32))
                history.append((base.work_view("q").copy(), base.work_view("ref_pose").copy()))
                (q_new, ref_new), (q_old, ref_old) = history[-1], history[-min(len(history), window + 1)]
                span = (min(len(history), window + 1) - 1) * dt
                d = (ref_new - ref_old) / span - (q_new - q_old) / span
                assert info["reward_velocity_window"] == float(np.exp(-k * float(np.sum(d * d))))
    finally:
        env.close()
