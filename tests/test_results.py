"""Result tables: fixed schemas, atomic writes, NaN never stored as a number, resume bookkeeping."""

from __future__ import annotations

from datetime import timedelta
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from orchestrator.results import (
    CURVES_SCHEMA,
    TRIALS_SCHEMA,
    ResultStore,
    TrialRecord,
    utc_now,
    write_atomic,
)
from orchestrator.spec import HP_PARAMS


def _record(tid: str, status: str = "complete", objective: float | None = 1.5, **values) -> TrialRecord:
    t0 = utc_now()
    return TrialRecord("s", "pd_tuning", "bound-1", tid, status, t0, t0 + timedelta(seconds=2),
                       {"objective": objective, "kp": 0.2, "kd": 0.8, **values})


def test_trials_schema_columns_and_types():
    names = TRIALS_SCHEMA.names
    for col in ("sweep", "kind", "trial_id", "objective", "status", "error", "started_at", "ended_at", "duration_s",
                "host", "git_commit", "model_path", "recording_path", "letter", "algo", "seed", "kp", "kd"):
        assert col in names
    for name, tp in HP_PARAMS.items():
        assert TRIALS_SCHEMA.field(name).type == (pa.int64() if tp is int else pa.float64())
    assert TRIALS_SCHEMA.field("started_at").type == pa.timestamp("us", tz="UTC")
    assert not TRIALS_SCHEMA.field("trial_id").nullable
    for col in ("trial_id", "env_steps", "wall_seconds", "reward", "term_pose"):
        assert col in CURVES_SCHEMA.names


def test_store_round_trip_and_schema_on_disk(tmp_path: Path):
    store = ResultStore(tmp_path)
    store.add(_record("a"), [{"sweep": "s", "trial_id": "a", "env_steps": 0, "wall_seconds": 0.1, "reward": 3.0}])
    store.add(_record("b", "failed", None, error="RuntimeError: boom"))
    trials = pq.read_table(tmp_path / "trials.parquet")
    assert trials.schema.equals(TRIALS_SCHEMA, check_metadata=False)
    assert pq.read_table(tmp_path / "curves.parquet").schema.equals(CURVES_SCHEMA, check_metadata=False)
    rows = trials.to_pylist()
    assert [r["trial_id"] for r in rows] == ["a", "b"]
    assert rows[0]["duration_s"] == pytest.approx(2.0)
    assert rows[1]["error"] == "RuntimeError: boom"
    again = ResultStore(tmp_path)
    assert again.done_ids == {"a", "b"} and len(again.curves) == 1
    with pytest.raises(ValueError, match="already recorded"):
        again.add(_record("a"))


def test_nan_objective_is_stored_as_null(tmp_path: Path):
    store = ResultStore(tmp_path)
    store.add(_record("n", "failed", float("nan")))
    assert pq.read_table(tmp_path / "trials.parquet").column("objective").to_pylist() == [None]


def test_orphan_curve_rows_are_dropped_on_load(tmp_path: Path):
    """A kill between the curves write and the trials write leaves curve rows of an unrecorded trial."""
    store = ResultStore(tmp_path)
    store.add(_record("a"))
    orphan = [{"sweep": "s", "trial_id": "ghost", "env_steps": 1, "wall_seconds": 1.0, "reward": 1.0}]
    write_atomic(pa.Table.from_pylist(orphan, schema=CURVES_SCHEMA), tmp_path / "curves.parquet")
    assert ResultStore(tmp_path).curves == []


def test_atomic_write_leaves_no_temp_file_and_keeps_old_on_failure(tmp_path: Path, monkeypatch):
    store = ResultStore(tmp_path)
    store.add(_record("a"))
    before = (tmp_path / "trials.parquet").read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(OSError):
        store.add(_record("b"))
    assert (tmp_path / "trials.parquet").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curves.parquet", "trials.parquet"]


def test_unknown_column_or_status_is_a_programming_error():
    with pytest.raises(ValueError, match="status"):
        _record("x", status="done")
    with pytest.raises(ValueError, match="unknown trials column"):
        _record("x", bogus=1)


def test_sweep_folder_refuses_a_different_spec(tmp_path: Path):
    from sweep_helpers import spec_of, tiny_pd

    from orchestrator.provenance import prepare_folder
    from sila_core.errors import ConfigError

    folder = tmp_path / "pd-test"
    assert prepare_folder(spec_of(tiny_pd()), folder, {}) is False
    assert prepare_folder(spec_of(tiny_pd()), folder, {}) is True  # same spec: a resume
    with pytest.raises(ConfigError, match=r"different spec \(pd_tuning.steps differs\)"):
        prepare_folder(spec_of(tiny_pd(steps=61)), folder, {})
