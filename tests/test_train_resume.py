"""A PPO run interrupted mid-way goes on from its last checkpoint with --resume."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sila_core.errors import ConfigError
from sila_core.learning import TrainConfig, read_curve, train
from sila_core.motion import load_motion, shipped_motion_path


class _Crash(Exception):
    pass


def _config(**kw) -> TrainConfig:
    values = {"n_envs": 2, "total_steps": 3072, "eval_every": 1024, "eval_steps": 100,
              "algo_params": {"n_steps": 256, "batch_size": 256}, **kw}
    return TrainConfig.from_preset("ppo", "fast", **values)


@pytest.mark.parametrize("async_rollouts", [False, True], ids=["sb3-loop", "async"])
def test_an_interrupted_run_resumes_where_it_stopped(tmp_path: Path, async_rollouts: bool) -> None:
    motion = load_motion(shipped_motion_path("B"))
    config = _config(async_rollouts=async_rollouts)

    def crash_after_two(point) -> bool:
        if point.steps >= 1024:
            raise _Crash
        return False

    with pytest.raises(_Crash):
        train(config, motion, tmp_path, on_evaluation=crash_after_two)
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "failed"
    before = read_curve(tmp_path / "curve.parquet")
    assert [c.steps for c in before] == [0, 1024]
    result = train(config, motion, tmp_path, resume=True)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["status"] == "finished" and run["resumed_from_steps"] == 1024
    steps = [c.steps for c in result.curve]
    assert steps[:2] == [0, 1024] and steps[-1] >= 3072 and steps == sorted(steps)
    assert result.curve[0].reward == before[0].reward


def test_resume_refuses_another_config_or_a_finished_run(tmp_path: Path) -> None:
    motion = load_motion(shipped_motion_path("B"))
    train(_config(total_steps=0), motion, tmp_path)
    with pytest.raises(ConfigError, match="has finished"):
        train(_config(total_steps=0), motion, tmp_path, resume=True)
    with pytest.raises(ConfigError, match="another config"):
        train(_config(total_steps=0, seed=5), motion, tmp_path, resume=True)
    with pytest.raises(ConfigError, match="replay buffer"):
        sac = TrainConfig.from_preset("sac", "fast", total_steps=0, n_envs=1, eval_steps=10)
        train(sac, motion, tmp_path / "sac")
        json_path = tmp_path / "sac" / "run.json"
        json_path.write_text(json_path.read_text().replace('"finished"', '"failed"'))
        train(sac, motion, tmp_path / "sac", resume=True)
