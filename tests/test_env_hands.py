"""The imitation env on every hand model: gymnasium's contract, the compiled step's kinematics
against the hand's forward kinematics, the C and Python control paths alike, motions by hand."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sila_core.env import RESIDUAL_ENV_ID, EnvConfig, ImitationEnv
from sila_core.errors import ConfigError, MotionError
from sila_core.evaluation import evaluate_retargeting
from sila_core.model.hands import HAND_MODELS, hand_model
from sila_core.model.kinematics import HandKinematics
from sila_core.motion import ReferenceMotion, load_motion, random_motion
from sila_core.sim import SimConfig


def _config(name: str) -> EnvConfig:
    return EnvConfig.residual(sim=SimConfig(hand_model=name))


@pytest.mark.parametrize("name", HAND_MODELS)
def test_gymnasium_make_takes_the_hand_model(name: str) -> None:
    env = gym.make(RESIDUAL_ENV_ID, motion=random_motion(1, hand=name), hand_model=name).unwrapped
    n = hand_model(name).num_joints
    assert env.action_space.shape == (n,)
    assert env.observation_space.shape == (1 + 2 * n + 3 * env.num_links + 4 * (env.num_links - 5),)
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("name", HAND_MODELS)
def test_the_steps_link_poses_are_the_hands_kinematics(name: str) -> None:
    kin = HandKinematics(hand=name)
    env = ImitationEnv(random_motion(2, hand=name), _config(name))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        env.step(rng.uniform(-1, 1, env.num_joints).astype(np.float32))
        state = env.state
        poses = kin.forward(state.angles)
        np.testing.assert_allclose(state.link_positions, poses.positions, atol=1e-12)
        np.testing.assert_allclose(np.abs(np.sum(state.link_quaternions[:-5] * poses.quaternions[:-5], axis=1)), 1.0,
                                   atol=1e-12)
        np.testing.assert_allclose(env.reference.tips, kin.fingertips(env.reference.pose), atol=1e-12)
    env.close()


def test_the_c_and_python_control_paths_agree_on_human23() -> None:
    motion = random_motion(4, hand="human23")
    a, b = ImitationEnv(motion, _config("human23")), ImitationEnv(motion, _config("human23"))
    if not a.sim.uses_c_calls:
        pytest.skip("PyBullet's C API is not reachable here (sila_core.sim.pybullet_capi.unavailable_reason)")
    b.sim.use_python_calls()
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    rng = np.random.default_rng(1)
    for _ in range(50):
        action = rng.uniform(-1, 1, 23).astype(np.float32)
        oa, ra, *_ = a.step(action)
        ob, rb, *_ = b.step(action)
        assert ra == rb
        np.testing.assert_array_equal(oa, ob)


def test_retargeting_scores_a_human23_motion_and_is_deterministic() -> None:
    motion = random_motion(5, hand="human23")
    config = EnvConfig(sim=SimConfig(hand_model="human23"))
    first = evaluate_retargeting(motion, steps=300, env_config=config).total
    assert 0 < first <= 300
    assert evaluate_retargeting(motion, steps=300, env_config=config).total == first


def test_a_motion_for_another_hand_is_one_line_naming_both() -> None:
    with pytest.raises(ConfigError, match="is for hand model 'paper15', expected one for 'human23'"):
        ImitationEnv(random_motion(1), _config("human23"))


def test_motions_round_trip_with_their_hand(tmp_path) -> None:  # noqa: ANN001
    motion = random_motion(6, hand="human23")
    path = motion.save(tmp_path / "m.parquet")
    back = load_motion(path)
    assert back.hand_model == "human23" and back.joint_names == hand_model("human23").joint_names
    np.testing.assert_array_equal(back.angles, motion.angles)
    with pytest.raises(MotionError, match=r"expected \(frames, 23\) for hand model 'human23'"):
        ReferenceMotion("x", np.zeros((3, 15)), 0.1, hand_model="human23")
    with pytest.raises(MotionError, match="hand_model: 'allegro', expected one of"):
        ReferenceMotion("x", np.zeros((3, 15)), 0.1, hand_model="allegro")


@pytest.mark.parametrize(("algo", "hand"), [("ppo", "human23"), ("sac", "human23"), ("ppo", "shadow"), ("sac", "leap")])
def test_fast_presets_train_save_and_load_on_every_hand(algo: str, hand: str, tmp_path) -> None:  # noqa: ANN001
    from dataclasses import replace

    from sila_core.learning import TrainConfig, evaluate_policy, load_policy, train
    from sila_core.learning.features import observation_layout, observation_size

    small = {"n_steps": 64, "batch_size": 64, "n_epochs": 1} if algo == "ppo" else {
        "learning_starts": 32, "batch_size": 32, "train_freq": 16, "gradient_steps": 1}
    cfg = TrainConfig.from_preset(algo, "fast", seed=0, total_steps=128, eval_every=128, n_envs=1, env_workers=0,
                                  async_rollouts=False, overlap_updates=False, compiled_update=False,
                                  algo_params=small)
    cfg = replace(cfg, env=replace(cfg.env, sim=replace(cfg.env.sim, hand_model=hand)))
    motion = random_motion(7, hand=hand)
    train(cfg, motion, out_dir=tmp_path)
    controller = load_policy(tmp_path / "model.zip")
    assert controller.env_config.sim.hand_model == hand
    assert observation_layout(cfg.policy_features, hand).split("/")[1] == hand
    assert controller.model.observation_space.shape == (observation_size(cfg.policy_features, hand),)
    assert controller.model.action_space.shape == (hand_model(hand).num_joints,)
    score = evaluate_policy(tmp_path / "model.zip", motion, steps=200).total
    assert 0 < score <= 200
    with pytest.raises(ConfigError, match=f"is for hand model 'paper15', expected one for '{hand}'"):
        evaluate_policy(tmp_path / "model.zip", random_motion(7), steps=10)


def test_a_human23_recording_loads_that_hands_urdf_and_every_joint(tmp_path) -> None:  # noqa: ANN001
    from orchestrator.recordings import recording_entities, write_evaluation_recording

    result = evaluate_retargeting(random_motion(8, hand="human23"), steps=40,
                                  env_config=EnvConfig(sim=SimConfig(hand_model="human23")))
    assert result.hand_model == "human23"
    path = write_evaluation_recording(result, tmp_path / "h.rrd", {"seed": 0})
    entities = recording_entities(path)
    assert "/simulated_hand/human23" in entities  # the URDF's root, from Rerun's URDF loader
    for joint in ("forearm_rot", "wrist_flex", "thumb_cmc_abd", "index_mcp_abd", "pinky_dip"):
        finger, kind = joint.split("_", 1)
        assert f"/joints/{finger}/{kind}/angle/simulated" in entities, joint


def test_the_lookahead_keeps_its_targets_within_the_hands_own_limits() -> None:
    # human23's joints go below 0 (spread, wrist, forearm): a paper15 clip to [0, 2] would cut
    # every such target to 0.
    from sila_core.control.lookahead import LookaheadController

    spec = hand_model("human23")
    motion = random_motion(3, hand="human23")
    env = ImitationEnv(motion, EnvConfig(sim=SimConfig(hand_model="human23")))
    obs, _ = env.reset(seed=0)
    ctrl = LookaheadController()
    negative = False
    for _ in range(20):
        targets = ctrl.targets(env, obs)
        assert np.all(targets >= np.array(spec.lower)) and np.all(targets <= np.array(spec.upper))
        negative |= bool(np.any(targets < -0.05))
        obs, *_ = env.step_targets(targets)
    assert negative
    env.close()
