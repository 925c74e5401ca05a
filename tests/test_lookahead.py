"""The one-step lookahead controller: a reference point for what reactive correction can reach."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sila_core.control.lookahead import LookaheadController
from sila_core.env import EnvConfig, ImitationEnv
from sila_core.errors import ConfigError
from sila_core.evaluation import evaluate, evaluate_lookahead, evaluate_retargeting
from sila_core.motion import load_motion, random_motion
from sila_core.sim import SimConfig


def test_with_no_iterations_it_is_retargeting() -> None:
    motion = random_motion(0)
    assert evaluate(LookaheadController(iterations=0), motion, 300).total == evaluate_retargeting(motion, 300).total


def test_it_closes_most_of_retargetings_gap_on_random_motions() -> None:
    # Measured on random_motion(0..2), 400 steps: retargeting 396.7-397.6, lookahead 399.93-399.96.
    # Self-collision off: random joint trajectories pass the fingers through each other, and a
    # contact stops both controllers alike, which is not what this compares.
    free = EnvConfig(sim=SimConfig(self_collision=False))
    for seed in range(3):
        motion = random_motion(seed)
        base = evaluate_retargeting(motion, 400, free).total
        ahead = evaluate_lookahead(motion, 400, free).total
        assert ahead - base > 0.8 * (400 - base), (seed, base, ahead)


def test_choosing_targets_leaves_the_simulation_untouched() -> None:
    env = ImitationEnv(random_motion(1))
    try:
        obs, _ = env.reset(seed=0, options={"start_time": 0.3})
        env.step(np.zeros(15))
        before = env.sim.joint_state(), env.time
        controller = LookaheadController()
        first = controller.targets(env, obs)
        np.testing.assert_array_equal(controller.targets(env, obs), first)
        after = env.sim.joint_state(), env.time
        np.testing.assert_array_equal(before[0][0], after[0][0])
        np.testing.assert_array_equal(before[0][1], after[0][1])
        assert before[1] == after[1]
    finally:
        env.close()


@pytest.mark.parametrize("held", [None, -np.inf])
def test_a_joint_held_by_a_contact_keeps_the_reference_as_its_target(held: float | None,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    # Measured on ACCEPT at 2 letters/s: 0.01 mm deep with the held joints left alone, 6.6 mm when
    # every joint takes the Newton step (-inf: none is held), whose target then jumps toward a
    # limit wherever the contact stops the joint.
    import sila_core.control.lookahead as lookahead
    from sila_core.control import make_controller
    from sila_core.legibility import SPELLING_READOUT, spell_score
    from sila_core.motion.words import SpellingConfig, compose

    if held is not None:
        monkeypatch.setattr(lookahead, "HELD", held)
    controller, config = make_controller("lookahead")
    result = spell_score(controller, compose("ACCEPT", SpellingConfig(rate=2.0)), config, SPELLING_READOUT)
    deepest_mm = 1e3 * float(result.evaluation.trace.penetration.max())
    assert (deepest_mm <= 1.0) == (held is None), deepest_mm


def test_the_free_response_is_measured_out_of_contact_on_every_hand() -> None:
    from sila_core.control.lookahead import free_response
    from sila_core.model.hands import HAND_MODELS, hand_model

    for hand in HAND_MODELS:
        gain = free_response(SimConfig(hand_model=hand), 0.05)
        # Measured: 0.15-0.24 of a target change in one step at the authors' gains, every joint.
        assert gain.shape == (hand_model(hand).num_joints,) and np.all(gain > 0.1), (hand, gain)


def test_same_motion_same_score() -> None:
    motion = random_motion(2)
    assert evaluate_lookahead(motion, 200).total == evaluate_lookahead(motion, 200).total


def test_on_the_authors_letter_b_it_passes_the_half_gap(authors_motion_dir: Path) -> None:
    # Measured: retargeting 1974.7, lookahead 1990.7-1991.2 (half-gap 1987.35).
    motion = load_motion(authors_motion_dir / "B.txt")
    base = evaluate_retargeting(motion).total
    assert evaluate_lookahead(motion).total > (base + 2000) / 2


@pytest.mark.parametrize(("kwargs", "word"), [({"iterations": -1}, "iterations"), ({"probe": 0.0}, "probe")])
def test_bad_settings_are_refused(kwargs: dict, word: str) -> None:
    with pytest.raises(ConfigError, match=word):
        LookaheadController(**kwargs)


def test_cli_evaluate_scores_the_lookahead_controller(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli import main

    path = random_motion(3).save(tmp_path / "m.parquet")
    assert main(["evaluate", str(path), "--steps", "200", "--json"]) == 0
    base = json.loads(capsys.readouterr().out)
    assert main(["evaluate", str(path), "--steps", "200", "--json", "--controller", "lookahead"]) == 0
    ahead = json.loads(capsys.readouterr().out)
    assert ahead["controller"] != base["controller"]
    assert ahead["total"] == pytest.approx(evaluate_lookahead(random_motion(3), 200).total)
    assert ahead["total"] > base["total"]


def test_cli_evaluate_refuses_a_controller_with_a_policy(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli import main

    path = random_motion(3).save(tmp_path / "m.parquet")
    assert main(["evaluate", str(path), "--policy", str(tmp_path / "model.zip"), "--controller", "lookahead"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--controller lookahead" in err and len(err.splitlines()) == 1
