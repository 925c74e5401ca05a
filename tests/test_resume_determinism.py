"""Resume never repeats a parameter point and reproduces the uninterrupted sweep.

Two levels:
- in process, without Ray: the driver's ask / write-row / tell sequence over a real study.db and
  trials.parquet, "killed" (a BaseException, which no handler catches) before each storage and
  Parquet write in turn, then resumed; every outcome must equal the uninterrupted run's;
- the CLI in a subprocess, SIGKILLed and Ctrl-C'd at several row counts, then compared with an
  uninterrupted run of the same spec (run in this process, on the session's local Ray: what the
  CLI runs, without a fifth Ray start).
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState
from sweep_helpers import tiny_pd, write_spec

import orchestrator.results as results
from orchestrator.backends.optuna import OptunaStudy
from orchestrator.results import TRIALS_FILE, TRIALS_SCHEMA, ResultStore, TrialRecord, read_table, utc_now
from orchestrator.sources import OptunaSource
from orchestrator.spec import load_spec
from orchestrator.sweep import SweepOptions, run_sweep

DISTS = {"kp": FloatDistribution(0.0, 1.0), "kd": FloatDistribution(0.0, 1.0)}
WRITES = ("create_new_trial", "set_trial_param", "set_trial_state_values", "set_trial_user_attr",
          "set_trial_system_attr")


class Killed(BaseException):
    """A simulated SIGKILL: nothing after the raise point runs, no `except Exception` sees it."""


def _objective(params: dict) -> float:
    return (params["kp"] - 0.3) ** 2 + (params["kd"] - 0.7) ** 2


def _drive(folder: Path, total: int, concurrency: int) -> None:
    """What orchestrator.sweep._Scheduler does, minus Ray: issue up to `concurrency`, and when one
    finishes, issue its replacement before its row is written and told (the scheduler's order)."""
    folder.mkdir(exist_ok=True)
    store = ResultStore(folder)
    study = OptunaStudy(folder / "study.db", "s", "minimize", DISTS, seed=7, id_prefix="b1", n_startup_trials=3)
    src = OptunaSource(study, "s", "minimize", total, store, {})
    pending = []

    def fill() -> None:
        while len(pending) < concurrency and (req := src.issue()) is not None:
            pending.append(req)

    fill()
    while pending:
        req = pending.pop(0)
        value = _objective(req.params)
        fill()
        now = utc_now()
        store.add(TrialRecord("t", "pd_tuning", "s", req.trial_id, "complete", now, now,
                              {"kp": req.params["kp"], "kd": req.params["kd"], "objective": value}))
        src.finish(req, "complete", value)


@pytest.fixture
def kill_switch(monkeypatch):
    """kill_switch(n): the n-th storage or Parquet write from now raises Killed before it happens."""
    state = {"left": None, "count": 0}

    def wrap(owner, name):
        real = getattr(owner, name)

        def guarded(*args, **kwargs):
            state["count"] += 1
            if state["left"] is not None:
                state["left"] -= 1
                if state["left"] <= 0:
                    state["left"] = None
                    raise Killed(name)
            return real(*args, **kwargs)

        monkeypatch.setattr(owner, name, guarded)

    for name in WRITES:
        wrap(optuna.storages.RDBStorage, name)
    wrap(results, "write_atomic")

    def arm(n: int | None) -> dict:
        state["left"], state["count"] = n, 0
        return state

    return arm


def _outcome(folder: Path) -> dict[str, tuple[float, float, float]]:
    return {r["trial_id"]: (r["kp"], r["kd"], r["objective"]) for r in read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()}


def _check_agreement(folder: Path, total: int) -> None:
    """trials.parquet and study.db tell the same story: every row is a COMPLETE trial with its value."""
    rows = read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()
    study = optuna.load_study(study_name="s", storage=f"sqlite:///{folder / 'study.db'}")
    complete = {t.user_attrs["sila_trial_id"]: t for t in study.trials if t.state == TrialState.COMPLETE}
    assert sorted(complete) == sorted(r["trial_id"] for r in rows)
    for r in rows:
        t = complete[r["trial_id"]]
        assert (t.params["kp"], t.params["kd"], t.value) == (r["kp"], r["kd"], r["objective"])
    assert not [t for t in study.trials if t.state in (TrialState.RUNNING, TrialState.WAITING)]
    assert [r["trial_id"] for r in sorted(rows, key=lambda r: r["trial_id"])] == [f"b1-{i:04d}" for i in range(total)]


@pytest.mark.parametrize("concurrency", [1, 2])
def test_a_kill_before_any_write_resumes_to_the_uninterrupted_result(tmp_path: Path, kill_switch, concurrency):
    total = 6
    ref = tmp_path / "ref"
    writes = kill_switch(None)
    _drive(ref, total, concurrency)
    expected = _outcome(ref)
    n_writes = writes["count"]
    assert len({(kp, kd) for kp, kd, _ in expected.values()}) == total
    # Every write boundary of the run, the last trials' included (stride 2 keeps the test fast
    # while still hitting each kind of write: the per-trial pattern has an odd number of them).
    for n in range(1, n_writes + 1, 2):
        folder = tmp_path / f"kill{n}"
        kill_switch(n)
        with pytest.raises(Killed):
            _drive(folder, total, concurrency)
        kill_switch(None)
        _drive(folder, total, concurrency)
        got = _outcome(folder)
        assert got == expected, f"kill before write {n} of {n_writes}: resume differs from the uninterrupted run"
        _check_agreement(folder, total)


def test_two_kills_in_a_row_still_reproduce_the_run(tmp_path: Path, kill_switch):
    ref, folder = tmp_path / "ref", tmp_path / "twice"
    kill_switch(None)
    _drive(ref, 5, 2)
    for n in (9, 4):  # the second kill lands inside the first resume's recovery
        kill_switch(n)
        with pytest.raises(Killed):
            _drive(folder, 5, 2)
    kill_switch(None)
    _drive(folder, 5, 2)
    assert _outcome(folder) == _outcome(ref)
    _check_agreement(folder, 5)


# ---- the CLI, really killed ---------------------------------------------------------------------
TIMEOUT_S = 600  # a hang guard, not a timing


def _cmd(spec: Path, out_root: Path) -> list[str]:
    return [sys.executable, "-m", "orchestrator.cli", "sweep", str(spec), "--out-root", str(out_root), "--quiet",
            "--recordings", "none"]


def _rows(folder: Path) -> list[dict]:
    return read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()


def _interrupt_at(cmd: list[str], folder: Path, rows: int, sig: int) -> None:
    # Its own session, so that SIGINT reaches Python as Ctrl-C would, with SIGINT's default action
    # restored: a shell starts background jobs (`make test &`, nohup) with SIGINT ignored, and the
    # child would inherit that (see test_sweep_resume).
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + TIMEOUT_S
    while len(_rows(folder)) < rows:
        if proc.poll() is not None:
            pytest.fail(f"sweep ended before {rows} rows: {proc.communicate()}")
        assert time.monotonic() < deadline, "sweep made no progress"
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=TIMEOUT_S)
    if sig == signal.SIGINT:
        assert proc.returncode == 130, err


def test_cli_resume_after_kills_repeats_no_point_and_finds_the_same_best(ray_local, tmp_path: Path):  # noqa: F811
    # 13 trials, one at a time: the first 10 are TPE's random start-up draws, the last 3 its model's
    # proposals, so both phases are resumed. One at a time because with two in flight the order
    # in which trials finish (timing) decides what TPE sees; see optuna_backend.
    doc = tiny_pd("pd-det", bounds=[1], trials_per_bound=13, steps=20)
    doc["execution"] = {"num_cpus_per_trial": 1, "max_concurrent": 1}
    doc["testing"] = {"trial_delay_s": 0.4}  # so that a trial is running at each interruption
    spec = write_spec(tmp_path, doc)
    ref_out, out = tmp_path / "ref", tmp_path / "out"
    # The uninterrupted reference: what `sila-orchestrate sweep` runs (orchestrator.commands.sweep),
    # in this process on the local Ray that is already up, rather than a CLI that starts its own.
    uninterrupted = run_sweep(load_spec(spec), SweepOptions(out_root=ref_out, recordings="none", quiet=True))
    assert uninterrupted.complete == 13 and not uninterrupted.resumed
    folder = out / "pd-det"
    for rows, sig in ((2, signal.SIGKILL), (6, signal.SIGINT), (11, signal.SIGKILL)):
        _interrupt_at(_cmd(spec, out), folder, rows, sig)
    done = subprocess.run(_cmd(spec, out), capture_output=True, text=True, timeout=TIMEOUT_S)
    assert done.returncode == 0, done.stderr

    got, ref = _rows(folder), _rows(ref_out / "pd-det")
    points = [(r["kp"], r["kd"]) for r in got]
    assert len(points) == 13 and len(set(points)) == 13, "a parameter point was tried twice"
    assert sorted(r["trial_id"] for r in got) == [f"b1-{i:04d}" for i in range(13)], "trial ids are contiguous"
    by_id = {r["trial_id"]: (r["kp"], r["kd"], r["objective"]) for r in got}
    assert by_id == {r["trial_id"]: (r["kp"], r["kd"], r["objective"]) for r in ref}
    best = min(got, key=lambda r: r["objective"])
    ref_best = min(ref, key=lambda r: r["objective"])
    assert (best["trial_id"], best["kp"], best["kd"]) == (ref_best["trial_id"], ref_best["kp"], ref_best["kd"])
    assert math.isfinite(best["objective"])
    study = optuna.load_study(study_name="pd-det/bound-1", storage=f"sqlite:///{folder / 'study.db'}")
    complete = {t.user_attrs["sila_trial_id"]: t.value for t in study.trials if t.state == TrialState.COMPLETE}
    assert complete == {r["trial_id"]: r["objective"] for r in got}
