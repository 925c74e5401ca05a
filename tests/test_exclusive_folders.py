"""One writer per folder, and nothing overwritten without --overwrite: sweeps and trainings take
an OS lock on their folder, and a second writer is refused at once, naming the holder."""

from __future__ import annotations

import hashlib
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sweep_helpers import spec_of, tiny_pd, write_spec

from orchestrator.cli import main
from orchestrator.results import TRIALS_FILE, TRIALS_SCHEMA, read_table
from orchestrator.sweep import SweepOptions, run_sweep
from sila_core.motion import shipped_motion_path
from sila_core.util.lock import LOCK_FILE, FolderLock, FolderLocked, claim_folder

TIMEOUT_S = 600  # a hang guard, not a timing
A = str(shipped_motion_path("A"))
# A training of one PPO rollout (64 steps) with two evaluations of 40 steps: about 2 s.
TINY_TRAIN = ["--steps", "64", "--n-envs", "1", "--env-workers", "0", "--no-async-rollouts", "--hidden", "16",
              "--set", "n_steps=64", "--set", "batch_size=32", "--set", "n_epochs=1", "--no-progress"]


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}


# ---- the lock itself -------------------------------------------------------------------------------
def test_a_second_holder_is_refused_with_the_first_named(tmp_path: Path) -> None:
    with FolderLock(tmp_path) as first:
        assert first.stale is None
        with pytest.raises(FolderLocked) as err:  # a second open file description conflicts, even in one process
            FolderLock(tmp_path, "sweep")
        msg = str(err.value)
        assert "\n" not in msg and f"in use by PID {os.getpid()} on {socket.gethostname()}" in msg
    assert not (tmp_path / LOCK_FILE).exists(), "a clean release removes the lock file"
    FolderLock(tmp_path).release()  # free again


def test_a_killed_holders_lock_is_taken_over_and_said(tmp_path: Path) -> None:
    lock = claim_folder(tmp_path / "new" / "run", "train --out")  # missing folders are created
    assert lock.created == tmp_path / "new" and lock.stale is None
    lock.release()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = dead.stdout.strip()
    (tmp_path / LOCK_FILE).write_text(f"PID {pid} on {socket.gethostname()}\n")  # as a SIGKILL leaves it
    with pytest.warns(UserWarning, match=f"took over the lock left by PID {pid} on"):
        lock = claim_folder(tmp_path, "sweep")
    assert lock.created is None and (tmp_path / LOCK_FILE).read_text().startswith(f"PID {os.getpid()} ")
    lock.release()


# ---- two sweeps on one folder ----------------------------------------------------------------------
def _sweep(spec: Path, out_root: Path) -> list[str]:
    return [sys.executable, "-m", "orchestrator.cli", "sweep", str(spec), "--out-root", str(out_root), "--quiet",
            "--recordings", "none"]


def _trials(folder: Path) -> list[tuple]:
    rows = read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()
    return sorted((r["trial_id"], r["status"], r["kp"], r["kd"], r["objective"]) for r in rows)


def test_a_second_sweep_on_the_same_folder_exits_2_at_once(ray_local, tmp_path: Path) -> None:
    doc = tiny_pd("pd-two", bounds=[1], trials_per_bound=3, steps=20)
    doc["testing"] = {"trial_delay_s": 3.0}  # the first is surely still running when the second is refused
    spec = write_spec(tmp_path, doc)
    out, alone = tmp_path / "out", tmp_path / "alone"
    first = subprocess.Popen(_sweep(spec, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lock = out / "pd-two" / LOCK_FILE
    deadline = time.monotonic() + TIMEOUT_S
    while not (lock.exists() and lock.read_text().strip()):
        assert first.poll() is None, f"the first sweep ended early: {first.communicate()}"
        assert time.monotonic() < deadline
        time.sleep(0.05)
    second = subprocess.run(_sweep(spec, out), capture_output=True, text=True, timeout=TIMEOUT_S)
    # Refused at once: while the first still runs, with one line and no summary (it ran no trial).
    assert first.poll() is None, "the first sweep should still be running when the second is refused"
    lines = second.stderr.strip().splitlines()
    assert second.returncode == 2 and len(lines) == 1, second.stderr
    assert f"in use by PID {first.pid} on {socket.gethostname()}" in lines[0]
    assert second.stdout == ""
    out1, err1 = first.communicate(timeout=TIMEOUT_S)
    assert first.returncode == 0, err1
    # The folder is a single run's: the same trials and bests as the same sweep run alone.
    summary = run_sweep(spec_of(doc), SweepOptions(out_root=alone, quiet=True, recordings="none"))
    assert _trials(out / "pd-two") == _trials(alone / "pd-two") and len(_trials(alone / "pd-two")) == 3
    assert out1.strip().split("best:")[1] == summary.line().split("best:")[1]
    def files(folder: Path) -> list[str]:  # SQLite's -wal/-shm stay while this process holds the study open
        return sorted(p.name for p in folder.iterdir() if not p.name.endswith(("-wal", "-shm")))

    assert files(out / "pd-two") == files(alone / "pd-two")
    assert not lock.exists()


# ---- train --out -----------------------------------------------------------------------------------
def test_a_second_train_onto_a_finished_run_refuses_and_changes_nothing(tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture) -> None:
    run = tmp_path / "run"
    assert main(["train", A, "--out", str(run), *TINY_TRAIN]) == 0
    capsys.readouterr()
    before = _digests(run)
    assert {"model.zip", "curve.parquet", "config.json", "run.json"} <= set(before)
    assert main(["train", A, "--seed", "5", "--out", str(run), *TINY_TRAIN]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds a run" in err[0] and "--overwrite" in err[0] and "--resume" in err[0]
    assert _digests(run) == before, "every file byte-identical"
    assert main(["train", A, "--out", str(run), "--resume", "--overwrite", *TINY_TRAIN]) == 2
    assert "expected one of them" in capsys.readouterr().err
    assert main(["train", A, "--seed", "5", "--out", str(run), "--resume", *TINY_TRAIN]) == 2
    assert "another config" in capsys.readouterr().err
    assert _digests(run) == before
    assert main(["train", A, "--seed", "5", "--out", str(run), "--overwrite", *TINY_TRAIN]) == 0
    assert '"seed": 5' in (run / "config.json").read_text()


def test_resume_with_nothing_to_resume_refuses(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    for out in (tmp_path / "missing", empty):
        assert main(["train", A, "--out", str(out), "--resume", *TINY_TRAIN]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "holds no run" in err[0], err
    assert not (tmp_path / "missing").exists() and list(empty.iterdir()) == []


def test_train_says_why_it_runs_more_steps_than_asked(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    args = [a if a != "64" else "40" for a in TINY_TRAIN]  # --steps 40: less than one rollout of 64
    assert main(["train", A, "--out", str(tmp_path / "run"), *args]) == 0
    out, err = capsys.readouterr()
    assert "note: --steps 40 runs as 64 (training stops only between whole rollouts" in err
    assert "after 64 steps (--steps 40, training stops only between whole rollouts of n_steps x n_envs = 64" in out
    assert "pybullet build time" not in out + err


def test_the_train_folder_is_locked_while_it_trains(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    run = tmp_path / "run"
    run.mkdir()
    with FolderLock(run):
        assert main(["train", A, "--out", str(run), *TINY_TRAIN]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"in use by PID {os.getpid()}" in err[0]
    assert list(run.iterdir()) == []
