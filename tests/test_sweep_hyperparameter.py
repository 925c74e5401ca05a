"""A hyperparameter search end to end on local Ray (tiny PPO budgets), and the pruning mailbox."""

from __future__ import annotations

from pathlib import Path

import optuna
import pyarrow.parquet as pq
from optuna.trial import TrialState
from sweep_helpers import spec_of, tiny_hp

from orchestrator.backends import ray as ray_backend
from orchestrator.results import CURVES_SCHEMA, TRIALS_SCHEMA
from orchestrator.sweep import SweepOptions, run_sweep


def test_quick_hyperparameter_sweep_end_to_end(ray_local, tmp_path: Path):  # noqa: F811
    spec = spec_of(tiny_hp("hp-e2e", trials=3))
    summary = run_sweep(spec, SweepOptions(out_root=tmp_path, quiet=True))
    folder = tmp_path / "hp-e2e"
    assert summary.recorded == 3 and summary.failed == 0 and summary.concurrency == 2
    trials = pq.read_table(folder / "trials.parquet")
    curves = pq.read_table(folder / "curves.parquet")
    assert trials.schema.equals(TRIALS_SCHEMA, check_metadata=False)
    assert curves.schema.equals(CURVES_SCHEMA, check_metadata=False)
    rows = trials.to_pylist()
    for r in rows:
        assert r["status"] in ("complete", "pruned")
        assert r["learning_rate"] in (1e-5, 3e-4) and 0.9 <= r["gamma"] <= 0.99
        assert r["algo"] == "ppo" and r["seeds"] == [0] and r["motion"] == "random:3"
        assert Path(r["model_path"]).is_file()
        assert 0 < r["objective"] <= 40  # a 40-step evaluation scores at most 40
        mine = [c for c in curves.to_pylist() if c["trial_id"] == r["trial_id"]]
        # Evaluations at 0, 64 and 128 steps; the pruner decides at 64 only.
        assert [c["env_steps"] for c in mine][:1] == [0]
        assert len(mine) == (3 if r["status"] == "complete" else 2)  # pruned: stopped at 64
        assert mine[-1]["reward"] == r["objective"]
    # Intermediate evaluations reached Optuna through the mailbox (what pruning decides on).
    study = optuna.load_study(study_name="hp-e2e/ppo", storage=f"sqlite:///{folder / 'study.db'}")
    for t in study.trials:
        assert t.state in (TrialState.COMPLETE, TrialState.PRUNED)
        assert sorted(t.intermediate_values) == [64]  # not 0 (untrained) nor 128 (the objective)


def test_several_seeds_per_trial(ray_local, tmp_path: Path):  # noqa: F811
    doc = tiny_hp("hp-seeds", trials=1, seeds=[0, 1])
    doc["hyperparameter"]["pruner"] = {"kind": "none"}
    doc["hyperparameter"]["train"]["total_steps"] = 64
    run_sweep(spec_of(doc), SweepOptions(out_root=tmp_path, quiet=True))
    (row,) = pq.read_table(tmp_path / "hp-seeds" / "trials.parquet").to_pylist()
    curves = pq.read_table(tmp_path / "hp-seeds" / "curves.parquet").to_pylist()
    assert row["seeds"] == [0, 1] and row["reward_std"] >= 0
    finals = [max((c for c in curves if c["seed"] == s), key=lambda c: c["env_steps"])["reward"] for s in (0, 1)]
    assert abs(row["objective"] - sum(finals) / 2) < 1e-9


def test_mailbox_carries_reports_and_decisions(ray_local):  # noqa: F811
    import time

    def _report_twice(mailbox: ray_backend.Mailbox) -> list[bool]:  # local: pickled by value for the worker
        return [mailbox.report("t1", 10, 1.0), mailbox.report("t1", 20, 2.0)]

    mailbox = ray_backend.Mailbox()
    try:
        handle = ray_backend.submit(_report_twice, (mailbox,), 1)
        seen = []
        deadline = time.monotonic() + 60
        while len(seen) < 2 and time.monotonic() < deadline:
            for trial_id, step, value in mailbox.drain():
                seen.append((trial_id, step, value))
                mailbox.decide(trial_id, step, step == 20)  # continue at 10, prune at 20
            time.sleep(0.05)
        assert seen == [("t1", 10, 1.0), ("t1", 20, 2.0)]
        assert ray_backend.outcome(handle).value == [False, True]
    finally:
        mailbox.close()


def test_successive_halving_counts_evaluations_not_env_steps(tmp_path: Path):
    """min_resource is in evaluations; trials report at env steps (here every 64)."""
    from orchestrator.results import ResultStore
    from orchestrator.sources import build_sources

    pruner = {"kind": "successive_halving", "min_resource": 2, "reduction_factor": 3}
    spec = spec_of(tiny_hp("hp-sh", pruner=pruner))
    (source,) = build_sources(spec, ResultStore(tmp_path / "hp-sh"), tmp_path / "study.db")
    study = source.study.study  # type: ignore[attr-defined]
    good = study.ask()
    for value, step in ((30.0, 64), (35.0, 128)):
        good.report(value, step)
        assert not good.should_prune()  # the sweep asks after every report; the pruner records rungs then
    study.tell(good, 36.0)
    worse = study.ask()
    worse.report(10.0, 64)
    assert not worse.should_prune()  # one evaluation: below the first rung
    worse.report(12.0, 128)
    assert worse.should_prune()  # two: judged against the better trial, and out
