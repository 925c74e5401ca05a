"""Resume after SIGKILL and clean Ctrl-C, for real: the CLI in a subprocess, killed mid-sweep."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState
from sweep_helpers import tiny_pd, write_spec

from orchestrator.backends.optuna import OptunaStudy
from orchestrator.results import TRIALS_FILE, TRIALS_SCHEMA, read_table

# Hang guards, not timings: on a loaded or slow host (seen: 3x slower, four jobs on 2 cores) a
# resumed 11-trial sweep, Ray start included, took more than 150 s.
TIMEOUT_S = 600


def _sweep_cmd(spec: Path, out_root: Path) -> list[str]:
    return [sys.executable, "-m", "orchestrator.cli", "sweep", str(spec), "--out-root", str(out_root), "--quiet",
            "--recordings", "none"]


def _rows(folder: Path) -> list[dict]:
    return read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()


def _default_sigint() -> None:
    # A shell runs background jobs (`make test &`, nohup) with SIGINT ignored, the child
    # inherits that, and Python then never raises KeyboardInterrupt: give the sweep the
    # disposition an interactive Ctrl-C would meet.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_and_wait_for_rows(cmd: list[str], folder: Path, rows: int) -> subprocess.Popen:
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    deadline = time.monotonic() + TIMEOUT_S
    while len(_rows(folder)) < rows:
        assert proc.poll() is None, f"sweep ended early: {proc.communicate()}"
        assert time.monotonic() < deadline, "sweep made no progress"
        time.sleep(0.1)
    return proc


def _spec(tmp_path: Path, name: str, trials: int = 6) -> Path:
    # Trials sleep 1.5 s so that two are surely running when the orchestrator is killed.
    doc = tiny_pd(name, bounds=[1], trials_per_bound=trials, steps=20)
    doc["testing"] = {"trial_delay_s": 1.5}
    return write_spec(tmp_path, doc)


def test_ctrl_c_then_sigkill_then_resume_loses_and_repeats_no_trial(tmp_path: Path):
    """One sweep, two trials in flight, interrupted twice: Ctrl-C cancels the running trials and
    exits 130; the resumed run is SIGKILLed with unrecorded trials running; the next run re-runs
    exactly those and keeps every finished row. (One sweep for both, not one each: every CLI run
    starts its own embedded Ray, which is most of this test's time.)"""
    spec, out = _spec(tmp_path, "pd-int", trials=8), tmp_path / "out"
    folder = out / "pd-int"
    storage = f"sqlite:///{folder / 'study.db'}"

    # Ctrl-C: running trials are cancelled, finished rows stay, exit 130 with the one-line hint.
    proc = _start_and_wait_for_rows(_sweep_cmd(spec, out), folder, 1)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 130, err
    assert "interrupted: cancelled" in err and "run the same command again to resume" in err
    kept = {r["trial_id"]: r for r in _rows(folder)}
    assert 1 <= len(kept) <= 5, "Ctrl-C should stop the sweep well before its end"

    # SIGKILL of the resumed run, two rows further on.
    proc = _start_and_wait_for_rows(_sweep_cmd(spec, out), folder, len(kept) + 2)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    before = {r["trial_id"]: r for r in _rows(folder)}
    assert len(kept) + 2 <= len(before) < 8 and kept.keys() <= before.keys()
    study = optuna.load_study(study_name="pd-int/bound-1", storage=storage)
    running = {t.user_attrs["sila_trial_id"] for t in study.trials if t.state == TrialState.RUNNING}
    # The driver asks replacements before it writes a row, so the kill leaves unrecorded trials
    # RUNNING. A trial can also be recorded but still RUNNING, if the kill fell between its
    # Parquet row (written first) and Optuna's tell; resume must keep that row, not re-run it.
    unrecorded = running - set(before)
    assert unrecorded, "the kill should leave unrecorded trials running"

    assert (folder / ".sila.lock").read_text().startswith(f"PID {proc.pid} on "), "the killed sweep's lock file"
    done = subprocess.run(_sweep_cmd(spec, out), capture_output=True, text=True, timeout=TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    assert f"took over the lock left by PID {proc.pid} on " in done.stderr
    assert not (folder / ".sila.lock").exists(), "a finished sweep removes its lock file"
    after = _rows(folder)
    ids = [r["trial_id"] for r in after]
    assert len(ids) == 8 and len(set(ids)) == 8, "no row lost or duplicated"
    assert all(r["status"] == "complete" for r in after)
    for tid, row in before.items():  # finished trials were kept, not run again
        again = next(r for r in after if r["trial_id"] == tid)
        assert again["ended_at"] == row["ended_at"] and again["kp"] == row["kp"]
    assert unrecorded <= set(ids), "unrecorded running trials are re-run under the same id"
    study = optuna.load_study(study_name="pd-int/bound-1", storage=storage)
    assert sum(t.state == TrialState.COMPLETE for t in study.trials) == 8
    assert not [t for t in study.trials if t.state in (TrialState.RUNNING, TrialState.WAITING)]


def test_recover_tells_recorded_trials_and_requeues_unrecorded_ones(tmp_path: Path):
    # The two states a SIGKILL can leave, made on purpose rather than by timing: trial 0 has its
    # Parquet row but was never told (killed between the two), trial 1 has no row.
    def open_study() -> OptunaStudy:
        return OptunaStudy(tmp_path / "study.db", "s", "maximize", {"kp": FloatDistribution(0.0, 1.0)}, seed=0,
                           id_prefix="b1")

    first = open_study()
    recorded, unrecorded = first.ask(), first.ask()
    del first  # the "killed" run: both trials stay RUNNING in the study

    again = open_study()
    requeued = again.recover({recorded.trial_id: {"status": "complete", "objective": 1234.5}})
    assert requeued == [unrecorded.trial_id]
    by_number = {t.number: t for t in again.study.trials}
    assert by_number[recorded.number].state == TrialState.COMPLETE
    assert by_number[recorded.number].value == 1234.5
    assert by_number[unrecorded.number].state == TrialState.FAIL
    rerun = again.ask()  # the enqueued re-run: same id, same parameters
    assert (rerun.trial_id, rerun.params) == (unrecorded.trial_id, unrecorded.params)
