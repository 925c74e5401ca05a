"""The env's fused step gives the numbers of the straightforward one, to the last bit.

`_ReferenceStep` is the env step written plainly (numpy reference sampling and target mapping,
HandSim.step, the StepKernel reward/observation); the env must reproduce its observations,
rewards and info exactly, for every action mode, with and without the per-step info.
"""

from __future__ import annotations

import numpy as np
import pytest

from sila_core.env import MAX_OBS_VELOCITY, EnvConfig, ImitationEnv
from sila_core.env.reward import FIXED_ROOT_ERROR, TERMS
from sila_core.env.step_kernel import StepKernel
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER
from sila_core.model.kinematics import FingerChains
from sila_core.motion import ReferenceMotion, random_motion
from sila_core.sim import HandSim

CONFIGS = {
    "paper": EnvConfig(),
    "residual": EnvConfig.residual(),
    "residual-clip": EnvConfig(action_mode="residual", residual_bounds="clip", residual_scale=0.5),
    "non-looping": EnvConfig.residual(feedback_gain=2.0),
}


class _ReferenceStep:
    """The env step as plain numpy + the StepKernel (what ImitationEnv did before fusing)."""

    def __init__(self, motion: ReferenceMotion, config: EnvConfig) -> None:
        self.motion, self.config = motion, config
        self.sim = HandSim(config.sim)
        r = config.reward
        self.kernel = StepKernel(FingerChains(), r.scales, r.weights, FIXED_ROOT_ERROR, MAX_OBS_VELOCITY)
        self.dt = config.sim.control_dt
        self.q = np.zeros(15)

    def measure(self, pose: np.ndarray, vel: np.ndarray) -> tuple[np.ndarray, float, dict]:
        q, qd = self.sim.joint_state()
        self.q = q
        total, errors, values, *_, obs = self.kernel(q, qd, pose, vel, self.motion.phase(self.sim.time))
        info = {"reward": float(total)}
        for k, name in enumerate(TERMS):
            info[f"reward_{name}"], info[f"error_{name}"] = float(values[k]), float(errors[k])
        return obs, float(total), info

    def reset(self, start: float) -> np.ndarray:
        pose, vel = self.motion.sample(start)
        self.sim.reset(pose, vel, time=start)
        return self.measure(pose, vel)[0]

    def targets(self, action: np.ndarray) -> np.ndarray:
        c = self.config
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        if c.action_mode == "absolute":
            return a + 1.0
        ref = self.motion.pose(self.sim.time + self.dt)
        if c.feedback_gain:
            ref = np.clip(ref + c.feedback_gain * (ref - self.q), JOINT_LOWER, JOINT_UPPER)
        if c.residual_bounds == "symmetric":
            width = np.minimum(c.residual_scale, np.minimum(ref - JOINT_LOWER, JOINT_UPPER - ref))
            return ref + np.maximum(width, 0.0) * a
        return np.clip(ref + c.residual_scale * a, JOINT_LOWER, JOINT_UPPER)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, dict]:
        self.sim.step(self.targets(action))
        obs, total, info = self.measure(*self.motion.sample(self.sim.time))
        info["time"] = self.sim.time
        return obs, total, info


@pytest.mark.parametrize("name", sorted(CONFIGS))
@pytest.mark.parametrize("step_info", [True, False])
def test_env_step_equals_the_plain_step_bit_for_bit(name: str, step_info: bool) -> None:
    config = CONFIGS[name]
    motion = random_motion(3, duration_s=1.0)
    if name == "non-looping":  # the reference's velocity is 0 past the end
        motion = ReferenceMotion("once", motion.angles, motion.frame_duration, loop=False)
    env = ImitationEnv(motion, config, step_info=step_info)
    ref = _ReferenceStep(motion, config)
    rng = np.random.default_rng(11)
    obs, info = env.reset(seed=7)
    np.testing.assert_array_equal(obs, ref.reset(info["start_time"]))
    for _ in range(300):  # past the motion's end (and its loop) from any start
        action = rng.uniform(-1.3, 1.3, 15).astype(np.float32)
        np.testing.assert_array_equal(env.action_to_targets(action), ref.targets(action))
        obs, reward, _, _, info = env.step(action)
        ref_obs, ref_reward, ref_info = ref.step(action)
        np.testing.assert_array_equal(obs, ref_obs)
        assert reward == ref_reward
        assert info == (ref_info if step_info else {})
        assert env.last_terms is not None and env.last_terms.as_info() == {k: v for k, v in ref_info.items() if k != "time"}
        q, qd = ref.sim.joint_state()
        np.testing.assert_array_equal(env.state.angles, q)
        np.testing.assert_array_equal(env.state.velocities, qd)
        np.testing.assert_array_equal(env.reference.pose, motion.sample(env.time)[0])
    env.close()
    ref.sim.close()


def test_explicit_targets_and_state_reads_between_steps() -> None:
    """step_targets and a sim moved outside the env (a lookahead's trial step) still agree."""
    motion = random_motion(5, duration_s=1.0)
    config = EnvConfig.residual()
    env, ref = ImitationEnv(motion, config), _ReferenceStep(motion, config)
    env.reset(seed=0, options={"start_time": 0.25})
    ref.reset(0.25)
    for k in range(40):
        if k % 3 == 0:  # explicit targets, as the retargeting and lookahead controllers give
            targets = env.reference_target() + 0.05
            obs, reward, *_ = env.step_targets(targets)
            ref.sim.step(targets)
            ref_obs, ref_reward, _ = ref.measure(*motion.sample(ref.sim.time))
        else:
            if k % 5 == 0:  # a trial step and restore, which moves the sim's time and back
                snap, t = env.sim.save_state(), env.sim.time
                env.sim.step(np.ones(15))
                env.sim.restore_state(snap, t, discard=True)
            action = np.full(15, 0.3 * np.sin(k), dtype=np.float32)
            obs, reward, *_ = env.step(action)
            ref_obs, ref_reward, _ = ref.step(action)
        np.testing.assert_array_equal(obs, ref_obs)
        assert reward == ref_reward
    env.close()
    ref.sim.close()


def test_state_and_reference_are_snapshots() -> None:
    """What evaluation keeps per step (angles, fingertips) is not overwritten by later steps."""
    env = ImitationEnv(random_motion(1, duration_s=1.0), EnvConfig.residual())
    env.reset(seed=0)
    env.step(np.zeros(15, np.float32))
    state, reference, tips = env.state, env.reference, env.state.fingertips.copy()
    angles = state.angles.copy()
    env.step(np.ones(15, np.float32))
    np.testing.assert_array_equal(state.angles, angles)
    np.testing.assert_array_equal(state.fingertips, tips)
    assert env.state is not state and env.reference is not reference
    assert env.term_value("pose") == env.last_terms.values["pose"]  # type: ignore[union-attr]
    env.reset(seed=0)
    assert env.last_terms is None
    env.close()
