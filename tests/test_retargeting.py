"""The retargeting baseline on the authors' letters, and `sila-orchestrate evaluate`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from orchestrator.cli import main
from sila_core.env import EnvConfig
from sila_core.evaluation import evaluate_retargeting
from sila_core.motion import load_motion, random_motion
from sila_core.sim import SimConfig

LETTERS = ("A", "B", "C", "D", "E", "F")


@pytest.mark.parametrize("letter", LETTERS)
def test_retargeting_scores_above_1800_on_the_authors_letters(authors_motion_dir: Path, letter: str) -> None:
    result = evaluate_retargeting(load_motion(authors_motion_dir / f"{letter}.txt"), steps=2000)
    assert result.steps == 2000
    assert 1800 < result.total <= 2000, result.total  # the paper: 1876-1941
    assert sum(result.term_sums.values()) == pytest.approx(result.total)
    assert result.term_sums["root"] == pytest.approx(2000 * 0.2 / 0.9)  # fixed palm: constant term


def test_traces_hold_reference_and_simulated_series() -> None:
    motion = random_motion(0)
    result = evaluate_retargeting(motion, steps=100)
    tr = result.trace
    assert tr.ref_angles.shape == tr.sim_angles.shape == (100, 15)
    np.testing.assert_allclose(tr.ref_angles[10], motion.pose(tr.time[10]))
    np.testing.assert_allclose(tr.reward.sum(), result.total)
    assert np.abs(tr.ref_angles - tr.sim_angles).mean() < 0.2


def test_worse_gains_score_lower() -> None:
    motion = random_motion(1)
    good = evaluate_retargeting(motion, 400).total
    weak = evaluate_retargeting(motion, 400, EnvConfig(sim=SimConfig(kp=0.01, kd=2.0))).total
    assert weak < good - 20


def test_cli_evaluate_prints_the_score(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = random_motion(2).save(tmp_path / "m.parquet")
    assert main(["evaluate", str(path), "--steps", "200", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["steps"] == 200 and 0 < out["total"] <= 200
    assert main(["evaluate", str(path), "--steps", "50", "--kp", "0.5", "--kd", "0.5"]) == 0
    assert "pose" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("content", "match"),
    [(None, "no such file"), ("{oops", "malformed JSON"), ('{"Frames": [[1, 2, 3]]}', "expected 23")],
)
def test_cli_bad_motion_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str | None, match: str
) -> None:
    path = tmp_path / "motion.json"
    if content is not None:
        path.write_text(content)
    assert main(["evaluate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert main(["evaluate", str(path), "--steps", "-5"]) == 2
