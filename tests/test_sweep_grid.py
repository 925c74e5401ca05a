"""A grid sweep (the Table II experiment) end to end on local Ray, with tiny budgets."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from sweep_helpers import spec_of

from orchestrator.provenance import TRAIN_CONFIGS_FILE
from orchestrator.results import TRIALS_SCHEMA
from orchestrator.sweep import SweepOptions, run_sweep
from sila_core.errors import ConfigError
from sila_core.learning.presets import PRESET_VALUES

TINY_TRAIN = {"preset": "fast", "total_steps": 128, "eval_every": 64, "n_envs": 1, "hidden_sizes": [16]}


def test_grid_runs_every_cell_plus_retargeting(ray_local, tmp_path: Path, monkeypatch):  # noqa: F811
    doc = {
        "name": "grid-e2e", "kind": "grid", "seed": 0,
        "execution": {"num_cpus_per_trial": 1, "max_concurrent": 2}, "recordings": "none",
        "grid": {
            "letters": ["A", "B"], "motions": "shipped", "seeds": [0, 1], "algos": ["ppo"],
            "retargeting": True, "eval_steps": 40,
            "train": {"ppo": {**TINY_TRAIN, "algo_params": {"n_steps": 64, "batch_size": 32, "n_epochs": 1}}},
        },
    }
    summary = run_sweep(spec_of(doc), SweepOptions(out_root=tmp_path, quiet=True))
    trials = pq.read_table(tmp_path / "grid-e2e" / "trials.parquet")
    assert trials.schema.equals(TRIALS_SCHEMA, check_metadata=False)
    rows = trials.to_pylist()
    # 2 letters x 2 seeds x 1 algorithm, plus one retargeting row per letter.
    assert summary.recorded == len(rows) == 6 and summary.failed == 0
    cells = sorted((r["letter"], r["algo"], r["seed"]) for r in rows if r["algo"] == "ppo")
    assert cells == [("A", "ppo", 0), ("A", "ppo", 1), ("B", "ppo", 0), ("B", "ppo", 1)]
    assert sorted(r["letter"] for r in rows if r["algo"] == "retargeting") == ["A", "B"]
    for r in rows:
        assert r["status"] == "complete" and 0 < r["objective"] <= 40  # all scored over the same 40 steps
    # No sampler: running the same grid again finds every cell done.
    again = run_sweep(spec_of(doc), SweepOptions(out_root=tmp_path, quiet=True))
    assert again.ran_now == 0 and again.recorded == 6
    # A resume after the preset the spec names has changed its values is refused, nothing written.
    folder = tmp_path / "grid-e2e"
    recorded = json.loads((folder / TRAIN_CONFIGS_FILE).read_text())
    assert recorded["grid.train.ppo"]["preset"] == "fast" and "seed" not in recorded["grid.train.ppo"]
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    monkeypatch.setitem(PRESET_VALUES, ("ppo", "fast"), {"activation": "tanh"})  # another network
    with pytest.raises(ConfigError, match=r"grid.train.ppo \(preset 'fast'\) now resolves to activation='tanh', "
                                          r"but this sweep's trials ran with activation='relu'"):
        run_sweep(spec_of(doc), SweepOptions(out_root=tmp_path, quiet=True))
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before
