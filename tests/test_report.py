"""The report renders for each kind (from synthetic tables, no Ray), and `query` runs DuckDB SQL."""

from __future__ import annotations

from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from sweep_helpers import spec_of, tiny_hp, tiny_pd

from orchestrator.cli import main
from orchestrator.provenance import prepare_folder
from orchestrator.report import pearson, write_report
from orchestrator.results import ResultStore, TrialRecord, utc_now
from orchestrator.spec import parse_spec


def _rec(spec, study: str, tid: str, objective, status: str = "complete", **values) -> TrialRecord:
    t0 = utc_now()
    return TrialRecord(spec.name, spec.kind, study, tid, status, t0, t0 + timedelta(seconds=1),
                       {"objective": objective, **values})


def _curve(spec, tid: str, rewards, **extra) -> list[dict]:
    return [{"sweep": spec.name, "trial_id": tid, "env_steps": 100 * i, "wall_seconds": float(i), "reward": r, **extra}
            for i, r in enumerate(rewards)]


def test_pd_report(tmp_path: Path):
    spec = spec_of(tiny_pd("pd-rep"))
    folder = tmp_path / spec.name
    prepare_folder(spec, folder, {})
    store = ResultStore(folder)
    rng = np.random.default_rng(0)
    for bound in (10.0, 1.0):
        for i in range(6):
            kp, kd = rng.uniform(0, bound, 2)
            store.add(_rec(spec, f"bound-{bound:g}", f"b{bound:g}-{i:04d}", float(kp + 0.1 * kd), kp=float(kp),
                           kd=float(kd), gain_bound=bound, eps_pose=0.1, eps_vel=float(kp + 0.1 * kd - 0.1)))
    store.add(_rec(spec, "bound-1", "b1-0099", None, "failed", error="RuntimeError: boom", gain_bound=1.0))
    text = write_report(folder).read_text()
    assert "## PD controller tuning" in text and "bound-10" in text and "bound-1" in text
    assert "Paper ([0, 1] sweep): best kp 0.22, kd 0.87" in text
    assert "RuntimeError: boom" in text
    assert (folder / "pd_error_scatter.png").stat().st_size > 1000


def test_hyperparameter_report(tmp_path: Path):
    spec = spec_of(tiny_hp("hp-rep"))
    folder = tmp_path / spec.name
    prepare_folder(spec, folder, {})
    store = ResultStore(folder)
    for i, (lr, gamma) in enumerate([(1e-5, 0.9), (3e-4, 0.95), (1e-5, 0.99), (3e-4, 0.91)]):
        store.add(_rec(spec, "hyperparameter", f"hp-{i:04d}", 30.0 + 10 * i, learning_rate=lr, gamma=gamma,
                       algo="ppo", reward_std=0.0),
                  _curve(spec, f"hp-{i:04d}", [20.0, 25.0, 30.0 + 10 * i], algo="ppo", seed=0))
    text = write_report(folder).read_text()
    assert "### Best trials" in text and "### Worst trials" in text
    best_block = text.split("### Best trials")[1].split("###")[0]
    assert best_block.index("hp-0003") < best_block.index("hp-0000")
    assert "| learning_rate |" in text and "| gamma |" in text
    assert (folder / "hp_curves.png").exists()


def test_grid_report_prints_table_ii(tmp_path: Path):
    spec = parse_spec({"name": "grid-rep", "kind": "grid", "grid": {"letters": ["A", "B"], "seeds": [0, 1],
                                                                 "algos": ["ppo", "sac"]}})
    folder = tmp_path / spec.name
    prepare_folder(spec, folder, {})
    store = ResultStore(folder)
    for letter in ("A", "B"):
        store.add(_rec(spec, "grid", f"{letter}-retargeting", 1900.0, letter=letter, algo="retargeting"))
        for algo, base in (("ppo", 1950.0), ("sac", 1850.0)):
            for seed in (0, 1):
                tid = f"{letter}-{algo}-s{seed}"
                store.add(_rec(spec, "grid", tid, base + 10 * seed, letter=letter, algo=algo, seed=seed),
                          _curve(spec, tid, [1800.0, base + 10 * seed + 20, base + 10 * seed], letter=letter, algo=algo,
                                 seed=seed))
    text = write_report(folder).read_text()
    assert "| letter | retargeting | paper | PPO mean ± std | paper | SAC mean ± std | paper |" in text
    assert "| A | 1900 | 1905 | 1955.0 ± 5.0 (n=2) | 1700 ± 106 | 1855.0 ± 5.0 (n=2) | 1661 ± 62 |" in text
    # Medians of the final scores and of each run's best evaluation (the curve peaks 20 above the end).
    assert "| A | 1955.0 | 1975.0 | 1700 | 1855.0 | 1875.0 | 1661 |" in text
    assert (folder / "grid_curves.png").exists()


def test_report_and_query_commands(tmp_path: Path, capsys):
    spec = spec_of(tiny_pd("pd-cli"))
    folder = tmp_path / spec.name
    prepare_folder(spec, folder, {})
    store = ResultStore(folder)
    for i in range(3):
        store.add(_rec(spec, "bound-1", f"b1-{i:04d}", float(i), kp=0.1 * i, kd=0.2, gain_bound=1.0))
    assert main(["report", str(folder)]) == 0
    assert main(["query", str(folder), "SELECT trial_id, objective FROM trials ORDER BY objective DESC LIMIT 1"]) == 0
    out = capsys.readouterr().out
    assert "b1-0002" in out and "report.md" in out
    assert main(["query", str(folder), "SELECT no_such_column FROM trials"]) == 2
    assert "query failed" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "nowhere")]) == 2


def test_pearson():
    assert pearson(np.array([1, 2, 3.0]), np.array([2, 4, 6.0])) == pytest.approx(1.0)
    assert np.isnan(pearson(np.array([1, 1, 1.0]), np.array([1, 2, 3.0])))
