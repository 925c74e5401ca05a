"""Learning: TrainConfig, train(), saved policies, and the train/evaluate CLI.

Budgets are tiny (one env, small nets, short evaluations) so the file runs in a few minutes
on two cores. Every training here uses the shipped letter A (1.2 s of motion).
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from train_helpers import tiny

from orchestrator.cli import main
from sila_core.control.retargeting import ZeroActionController
from sila_core.errors import ConfigError, PolicyError
from sila_core.evaluation import evaluate
from sila_core.learning import (
    MODEL_FILE,
    PolicyController,
    TrainConfig,
    evaluate_policy,
    load_policy,
    read_curve,
    train,
)
from sila_core.learning.features import observation_size
from sila_core.motion import ReferenceMotion, load_motion, shipped_motion_path

MOTION_PATH = shipped_motion_path("A")


@pytest.fixture(scope="module")
def motion():
    return load_motion(MOTION_PATH)


# ---- config ------------------------------------------------------------------------------
def test_presets_resolve_and_paper_is_the_authors_formulation() -> None:
    paper = TrainConfig.from_preset("ppo", "paper")
    assert paper.env.action_mode == "absolute" and paper.env.random_start and paper.env.termination_pose_error is None
    assert paper.hidden_sizes == (1024, 512) and paper.env.episode_steps == 2000 and paper.env.feedback_gain == 0
    p = paper.algo_params
    assert (p["learning_rate"], p["gamma"], p["n_steps"], p["batch_size"], p["n_epochs"]) == (3e-6, 0.95, 4096, 256, 3)
    fast = TrainConfig.from_preset("ppo")
    assert fast.preset == "fast" and fast.env.action_mode == "residual" and fast.env.feedback_gain == 4.0
    sac = TrainConfig.from_preset("sac")
    assert sac.algo == "sac" and sac.algo_params["train_freq"] >= 1


def test_paper_tuned_stays_in_the_paper_formulation() -> None:
    paper, tuned = TrainConfig.from_preset("ppo", "paper"), TrainConfig.from_preset("ppo", "paper-tuned")
    assert tuned.env == paper.env and tuned.env.action_mode == "absolute" and tuned.env.feedback_gain == 0
    # The paper's observation, then its phase on a Fourier basis (test_policy_features.py).
    assert tuned.train_reward is None and tuned.policy_features == "phase_fourier" and tuned.per_joint_actor is None
    assert tuned.algo_params["learning_rate"] > paper.algo_params["learning_rate"]
    sac_paper, sac_tuned = TrainConfig.from_preset("sac", "paper"), TrainConfig.from_preset("sac", "paper-tuned")
    assert sac_tuned.env == sac_paper.env == paper.env and sac_tuned.train_reward is None
    assert sac_tuned.policy_features == "phase_fourier" and sac_tuned.reward_offset == sac_paper.reward_offset == 0
    assert sac_tuned.algo_params["ent_coef"] != "auto"  # SB3's default does not learn here (docs/results.md)


def test_a_preset_one_algorithm_lacks_is_refused_by_name(monkeypatch) -> None:
    from sila_core.learning.presets import PRESET_VALUES

    monkeypatch.delitem(PRESET_VALUES, ("sac", "paper-tuned"))
    with pytest.raises(ConfigError, match="not defined for sac, expected one of fast, paper, spell"):
        TrainConfig.from_preset("sac", "paper-tuned")


@pytest.mark.parametrize(("algo", "per_joint_actor"), [("ppo", (8,)), ("ppo", None), ("sac", (8,)), ("sac", None)])
@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_activation_is_the_nonlinearity_of_every_hidden_layer(motion, algo: str, per_joint_actor, activation: str) -> None:
    from torch import nn

    from sila_core.learning.algorithms import build_model, make_vec_env

    features = "tracking" if per_joint_actor else "none"
    cfg = tiny(algo=algo, activation=activation, per_joint_actor=per_joint_actor, policy_features=features,
               pool_joint_scales=bool(per_joint_actor), hidden_sizes=(8, 8))
    venv = make_vec_env(cfg, motion)
    try:
        policy = build_model(cfg, venv).policy
    finally:
        venv.close()
    kinds = {type(m) for m in policy.modules() if isinstance(m, (nn.ReLU, nn.Tanh))}
    assert kinds == {nn.ReLU if activation == "relu" else nn.Tanh}
    # actor and critic hidden layers: the per-joint trunk or MLP, and the value / Q networks
    assert sum(isinstance(m, (nn.ReLU, nn.Tanh)) for m in policy.modules()) >= (2 if per_joint_actor else 3)


def test_paper_presets_keep_sb3s_nonlinearity() -> None:
    for algo, preset in (("ppo", "paper"), ("ppo", "paper-tuned"), ("ppo", "spell")):
        assert TrainConfig.from_preset(algo, preset).activation == "tanh", preset
    for preset in ("paper", "paper-tuned", "fast", "spell"):
        assert TrainConfig.from_preset("sac", preset).activation == "relu", preset


def test_config_round_trips_through_json() -> None:
    cfg = TrainConfig.from_preset("sac", "fast", seed=3, algo_params={"learning_rate": 1e-4}, env={"sim": {"kp": 0.3}})
    again = TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert again == cfg
    assert again.algo_params["learning_rate"] == 1e-4 and again.env.sim.kp == 0.3
    assert again.algo_params["gamma"] == cfg.algo_params["gamma"]  # merged, not replaced


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: TrainConfig.from_preset("dqn"), ["algo", "'dqn'", "ppo, sac"]),
        (lambda: TrainConfig.from_preset("ppo", "slow"), ["preset", "'slow'", "fast, paper"]),
        (lambda: TrainConfig.from_preset("ppo", total_steps=-1), ["total_steps", "-1", ">= 0"]),
        (lambda: TrainConfig.from_preset("ppo", n_envs=0), ["n_envs", ">= 1"]),
        (lambda: TrainConfig.from_preset("ppo", hidden_sizes=()), ["hidden_sizes", "positive integers"]),
        (lambda: TrainConfig.from_preset("ppo", algo_params={"n_stepz": 5}), ["n_stepz", "expected some of"]),
        (lambda: TrainConfig.from_preset("ppo", algo_params={"train_freq": 5}), ["train_freq", "ppo"]),
        (lambda: TrainConfig.from_preset("ppo", algo_params={"learning_rate": -1}), ["learning_rate", "positive"]),
        (lambda: TrainConfig.from_preset("ppo", bogus=1), ["bogus", "unknown"]),
        (lambda: TrainConfig.from_preset("ppo", env={"action_mode": "x"}), ["action_mode", "absolute, residual"]),
        (lambda: TrainConfig.from_preset("ppo", eval_steps=5000), ["eval_steps", "2000"]),
        (lambda: TrainConfig.from_preset("ppo", train_reward={"k_velosity": 1}), ["train_reward", "k_velosity"]),
        (lambda: TrainConfig.from_preset("ppo", train_reward={"k_velocity": -1}), ["k_velocity", ">= 0"]),
        (lambda: TrainConfig.from_preset("ppo", pool_joint_scales="yes"), ["pool_joint_scales", "true or false"]),
        (lambda: TrainConfig.from_preset("ppo", activation="gelu"), ["activation", "'gelu'", "relu, tanh"]),
        (lambda: TrainConfig.from_preset("sac", pool_joint_scales=True, policy_features="none", per_joint_actor=None),
         ["pool_joint_scales", "policy_features: tracking"]),
    ],
)
def test_config_validation_errors_are_clear_one_liners(call, words) -> None:
    with pytest.raises(ConfigError) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_train_reward_shapes_training_only(motion) -> None:
    """The training envs get `train_reward`; every score keeps the env's (the paper's) reward."""
    from sila_core.learning.algorithms import local_vec_env

    cfg = tiny(total_steps=0, train_reward={"k_velocity": 0.0})
    assert TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    venv = local_vec_env(cfg, motion)
    try:
        venv.seed(0)  # else the random start phase comes from OS entropy (SB3 seeds it in learn)
        venv.reset()
        rng = np.random.default_rng(0)
        errors = []
        base = venv.venv.envs[0].unwrapped  # the training envs give no per-step info dict
        for _ in range(5):
            venv.step(rng.uniform(-1, 1, (1, 15)).astype(np.float32))
            assert base.last_terms.values["velocity"] == 1.0  # k_velocity 0: exp(0) whatever the velocity error
            errors.append(base.last_terms.errors["velocity"])
        assert max(errors) > 0
    finally:
        venv.close()
    shaped, plain = train(cfg, motion), train(tiny(total_steps=0), motion)
    assert shaped.final_reward == plain.final_reward  # scored with the env's reward


def test_pooled_joint_scales_share_one_scale_per_channel_in_training_and_evaluation(motion, tmp_path: Path) -> None:
    """pool_joint_scales: each tracking channel is divided by one scale for its 15 joints, and the
    saved policy's normaliser gives the policy exactly the inputs the training envs gave it."""
    from sila_core.learning import ObsNormalizer
    from sila_core.learning.algorithms import local_vec_env
    from sila_core.learning.features import TRACKING_JOINT_CHANNELS

    cfg = tiny(policy_features="tracking", pool_joint_scales=True, total_steps=512, eval_every=10_000)
    venv = local_vec_env(cfg, motion)
    try:
        venv.seed(0)
        venv.reset()
        rng = np.random.default_rng(0)
        for _ in range(100):
            obs, *_ = venv.step(rng.uniform(-1, 1, (1, 15)).astype(np.float32))
        raw, mean, var = venv.get_original_obs()[0], venv.obs_rms.mean, venv.obs_rms.var
        frozen = ObsNormalizer.from_vecnormalize(venv)
        np.testing.assert_array_equal(frozen(raw), obs[0])  # what evaluation feeds = what training fed
        np.testing.assert_allclose(venv.unnormalize_obs(obs)[0], raw, rtol=1e-5, atol=1e-5)
        for channel in TRACKING_JOINT_CHANNELS:
            assert var[channel].max() > 4 * var[channel].min()  # the joints' own scales do differ
            expected = (raw[channel] - mean[channel]) / np.sqrt(var[channel].mean() + 1e-8)
            np.testing.assert_allclose(obs[0][channel], np.clip(expected, -10, 10), rtol=1e-5, atol=1e-6)
    finally:
        venv.close()
    result = train(cfg, motion, tmp_path)
    loaded = load_policy(result.model_path)
    for channel in TRACKING_JOINT_CHANNELS:
        assert np.ptp(loaded.normalizer.var[channel]) == 0.0
    assert evaluate(loaded, motion, cfg.eval_steps, cfg.env).total == result.final_reward


# ---- training ----------------------------------------------------------------------------
def test_same_seed_gives_identical_curves(motion) -> None:
    for algo in ("ppo", "sac"):
        cfg = tiny(algo, total_steps=512, eval_every=256, eval_steps=100)
        a, b = train(cfg, motion), train(cfg, motion)
        assert [(c.steps, c.reward, c.term_sums) for c in a.curve] == [(c.steps, c.reward, c.term_sums) for c in b.curve]
        assert len(a.curve) >= 3
        if algo == "ppo":
            c = train(TrainConfig.from_dict({**cfg.to_dict(), "seed": 1}), motion)
            assert [p.reward for p in c.curve[1:]] != [p.reward for p in a.curve[1:]]  # the seed matters


def test_sac_paper_tuned_trains_and_its_saved_policy_scores_the_same(motion, tmp_path: Path) -> None:
    # The preset's networks and inputs with a budget a test affords: two updates of 8 gradient steps.
    cfg = TrainConfig.from_preset("sac", "paper-tuned", total_steps=768, eval_every=10_000, eval_steps=100,
                                  algo_params={"learning_starts": 256, "buffer_size": 2_000})
    result = train(cfg, motion, tmp_path)
    loaded = load_policy(result.model_path)
    assert result.steps >= 768 and evaluate(loaded, motion, cfg.eval_steps, cfg.env).total == result.final_reward


def test_save_load_evaluate_gives_the_identical_score(motion, tmp_path: Path) -> None:
    from stable_baselines3 import PPO

    cfg = tiny(total_steps=512, eval_every=10_000)
    result = train(cfg, motion, tmp_path)
    assert result.model_path == tmp_path / MODEL_FILE and result.model_path.is_file()
    assert evaluate_policy(result.model_path, motion, cfg.eval_steps).total == result.final_reward
    # Without an env config, evaluate() uses the one the policy was trained with.
    assert evaluate(load_policy(result.model_path), motion, cfg.eval_steps).total == result.final_reward
    model, normalizer = load_policy(result.model_path)
    assert normalizer is not None and normalizer.mean.shape == (observation_size(cfg.policy_features),)
    PPO.load(result.model_path)  # a plain SB3 zip
    curve = read_curve(tmp_path / "curve.parquet")
    assert [c.reward for c in curve] == [c.reward for c in result.curve]
    assert TrainConfig.from_dict(json.loads((tmp_path / "config.json").read_text())) == cfg
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["seed"] == cfg.seed and run["status"] == "finished" and "git_commit" in run


def test_a_short_training_beats_the_zero_action_policy() -> None:
    """Learning works: PPO improves on the zero-action policy within 10k steps.

    Absolute actions (action 0 holds every joint at 1 rad) on a held pose 0.25 rad away, a
    task where the reward has a slope to climb (on the letters, absolute-mode rewards are
    flat near the zero action and 20k steps change nothing: measured 154.8 -> 154.6 over
    500 steps; in residual mode the zero action is retargeting itself). Measured with this
    exact config (seed 0, tanh; ReLU is at 109.3 at 10k): zero action 102.3 of 200, trained 105.3 at 5k steps, 143.8 at
    10k. The margin of 20 is half the measured gain, so a training that does not learn fails.
    """
    motion = ReferenceMotion("hold", np.full((2, 15), 1.25), 0.5)
    cfg = TrainConfig.from_preset(
        "ppo", "fast", total_steps=10_000, n_envs=1, eval_every=5000, eval_steps=200, hidden_sizes=(32, 32), activation="tanh",
        env={"action_mode": "absolute", "feedback_gain": 0.0, "episode_steps": 200}, policy_features="none", per_joint_actor=None,
        pool_joint_scales=False, train_reward=None, train_velocity_window=1,
        algo_params={"n_steps": 512, "batch_size": 128, "n_epochs": 5, "learning_rate": 1e-3, "log_std_init": -1.0},
    )

    zero = evaluate(ZeroActionController(), motion, cfg.eval_steps, cfg.env).total
    result = train(cfg, motion)
    assert abs(result.curve[0].reward - zero) < 2.0  # the untrained policy acts ~0
    assert result.final_reward > zero + 20.0, (zero, [c.reward for c in result.curve])


def result_model(cfg: TrainConfig, motion: ReferenceMotion):
    from sila_core.learning.algorithms import build_model, make_vec_env

    venv = make_vec_env(cfg, motion)
    try:
        return build_model(cfg, venv)
    finally:
        venv.close()


def test_a_crash_leaves_the_last_checkpoint_and_the_curve_so_far(motion, tmp_path: Path) -> None:
    calls = []

    def crash(point) -> bool:
        calls.append(point)
        if len(calls) == 2:
            raise RuntimeError("simulated crash")
        return False

    with pytest.raises(RuntimeError, match="simulated crash"):
        train(tiny(total_steps=2048), motion, tmp_path, on_evaluation=crash)
    table = pq.read_table(tmp_path / "curve.parquet")
    assert table.num_rows == 2 and table.column("steps").to_pylist() == [0, calls[1].steps]
    assert load_policy(tmp_path / MODEL_FILE).model.num_timesteps == calls[1].steps
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["status"] == "failed" and "simulated crash" in run["error"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files left


def test_on_evaluation_true_prunes(motion) -> None:
    result = train(tiny(total_steps=4096), motion, on_evaluation=lambda p: p.steps > 0)
    assert result.pruned and len(result.curve) == 2 and result.steps < 4096


# ---- bad policies ------------------------------------------------------------------------
def test_load_policy_refuses_what_is_not_a_sila_policy(tmp_path: Path) -> None:
    import gymnasium as gym
    from stable_baselines3 import PPO

    with pytest.raises(PolicyError, match="no such file"):
        load_policy(tmp_path / "missing.zip")
    (tmp_path / "text.zip").write_text("hello")
    with pytest.raises(PolicyError, match="not a zip archive"):
        load_policy(tmp_path / "text.zip")
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as zf:
        zf.writestr("readme.txt", "x")
    with pytest.raises(PolicyError, match="expected an SB3 policy"):
        load_policy(tmp_path / "other.zip")
    PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, device="cpu").save(tmp_path / "pendulum.zip")
    with pytest.raises(PolicyError, match=r"observations of shape \(3,\), expected \(151,\)") as info:
        load_policy(tmp_path / "pendulum.zip")
    assert "\n" not in str(info.value)


def test_load_policy_refuses_another_observation_layout(motion, tmp_path: Path) -> None:
    result = train(tiny(total_steps=0), motion, tmp_path)
    src, dst = result.model_path, tmp_path / "relabelled.zip"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.namelist():
            data = zin.read(item)
            if item == "sila_policy.json":
                meta = json.loads(data)
                meta["obs_layout"] = "sila-obs-v0/120"
                data = json.dumps(meta).encode()
            zout.writestr(item, data)
    with pytest.raises(PolicyError, match="observation layout sila-obs-v0/120, expected sila-obs-v1/151"):
        load_policy(dst)


# ---- CLI ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [
        ["train", str(MOTION_PATH), "--algo", "dqn", "--out", "{tmp}"],
        ["train", str(MOTION_PATH), "--preset", "slow", "--out", "{tmp}"],
        ["train", str(MOTION_PATH), "--steps", "-5", "--out", "{tmp}"],
        ["train", "{tmp}/missing.txt", "--out", "{tmp}/run"],
        ["train", str(MOTION_PATH), "--hidden", "big", "--out", "{tmp}"],
        ["evaluate", "--policy", "{tmp}/missing.zip", str(MOTION_PATH)],
        ["evaluate", "--policy", str(MOTION_PATH), str(MOTION_PATH)],
    ],
)
def test_cli_bad_input_exits_2_with_one_line(argv, tmp_path: Path, capsys) -> None:
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error:" in err, err


def test_cli_train_then_evaluate_policy(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run"
    argv = ["train", str(MOTION_PATH), "--steps", "256", "--n-envs", "1", "--hidden", "16,16", "--seed", "4",
            "--set", "n_steps=128", "--set", "batch_size=64", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    for name in ("model.zip", "best_model.zip", "config.json", "run.json", "curve.parquet"):
        assert (out / name).is_file(), name
    assert json.loads((out / "config.json").read_text())["algo_params"]["n_steps"] == 128
    assert json.loads((out / "run.json").read_text())["seed"] == 4
    final = read_curve(out / "curve.parquet")[-1].reward
    capsys.readouterr()
    assert main(["evaluate", "--policy", str(out / "model.zip"), str(MOTION_PATH), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["total"] == pytest.approx(final, abs=1e-9)


def test_cli_train_env_workers(tmp_path: Path, capsys) -> None:
    from orchestrator.cli import build_parser
    from orchestrator.commands.train import _checked_config

    argv = ["train", str(MOTION_PATH), "--n-envs", "4", "--env-workers", "2", "--no-async-rollouts"]
    assert _checked_config(build_parser().parse_args(argv)).env_workers == 2
    assert _checked_config(build_parser().parse_args(argv[:2])).env_workers == 0  # the preset's
    for flag, value in (("--async-rollouts", True), ("--no-async-rollouts", False)):
        assert _checked_config(build_parser().parse_args([*argv[:2], flag])).async_rollouts is value
    sac = [*argv[:2], "--algo", "sac"]
    assert _checked_config(build_parser().parse_args(sac)).overlap_updates is True  # the preset's
    one_process = _checked_config(build_parser().parse_args([*sac, "--no-overlap-updates", "--env-workers", "0"]))
    assert one_process.overlap_updates is False and one_process.env_workers == 0
    bad = tmp_path / "bad"
    assert main(["train", str(MOTION_PATH), "--n-envs", "2", "--env-workers", "3", "--out", str(bad), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "env_workers" in err and err.count("\n") == 1, err
    assert not bad.exists()


@pytest.mark.parametrize(("algo", "per_joint_actor"), [("ppo", None), ("ppo", (16,)), ("sac", None), ("sac", (16,))])
def test_policy_controller_action_is_sb3_predict(motion, algo: str, per_joint_actor) -> None:
    """The controller computes the mean action itself (predict's overhead dominated evaluations)."""
    import torch

    from sila_core.learning.algorithms import build_model, make_vec_env

    cfg = tiny(algo, policy_features="tracking", per_joint_actor=per_joint_actor)
    venv = make_vec_env(cfg, motion)
    try:
        model = build_model(cfg, venv)
        head = model.policy.action_net if algo == "ppo" else model.policy.actor.mu
        torch.nn.init.normal_(head.weight, std=0.5)  # actions well away from 0, some clipped
        ctrl = PolicyController(model, None, cfg.env, features=cfg.policy_features)
        model.policy.set_training_mode(False)
        rng = np.random.default_rng(1)
        for _ in range(20):
            obs = rng.normal(size=observation_size(cfg.policy_features)).astype(np.float32)
            expected, _ = model.predict(obs, deterministic=True)
            np.testing.assert_array_equal(ctrl.action(obs), expected.astype(np.float64))
    finally:
        venv.close()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_learning_rate_follows_the_anneal_schedule(motion, tmp_path: Path, algo: str) -> None:
    """learning_rate -> learning_rate_final, linear in env steps over learning_rate_anneal_steps, then held."""
    schedule = {"learning_rate": 3e-4, "learning_rate_final": 3e-5, "learning_rate_anneal_steps": 512}
    result = train(tiny(algo, total_steps=1024, eval_every=10_000, algo_params=schedule), motion, tmp_path)
    model = load_policy(result.model_path).model
    # Half-way through the steps (progress remaining 0.75 of 1024 = step 256) it is half-way down.
    assert model.lr_schedule(0.75) == pytest.approx(1.65e-4)
    # The last update came after step 512, so every optimizer ran at the final rate (SAC's actor
    # at actor_lr_scale times it).
    optimizer = model.policy.optimizer if algo == "ppo" else model.critic.optimizer
    assert optimizer.param_groups[0]["lr"] == pytest.approx(3e-5)
    # An anneal longer than the run is cut short, not compressed: 1024 of 2048 steps is half-way.
    from sila_core.learning.algorithms import build_model, make_vec_env

    longer = tiny(algo, total_steps=1024, algo_params={**schedule, "learning_rate_anneal_steps": 2048})
    venv = make_vec_env(longer, motion)
    try:
        assert build_model(longer, venv).lr_schedule(0.0) == pytest.approx(1.65e-4)
    finally:
        venv.close()
    # dataclasses.replace, not a preset merge: PPO's preset already sets both keys.
    with pytest.raises(ConfigError, match="learning_rate_final and learning_rate_anneal_steps go together"):
        replace(longer, algo_params={"learning_rate_final": 3e-5})
    with pytest.raises(ConfigError, match="learning_rate_anneal_steps: 0, expected a positive integer"):
        tiny(algo, algo_params={"learning_rate_final": 3e-5, "learning_rate_anneal_steps": 0})
