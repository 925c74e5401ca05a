"""Bad input at the orchestrator's boundary: one line naming the thing, exit 2, nothing written."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from sweep_helpers import REPO_ROOT, spec_of, tiny_hp, tiny_pd, write_spec

from orchestrator.backends import ray as ray_backend
from orchestrator.cli import main
from orchestrator.commands.query import query
from orchestrator.inputs import load_motion_file
from orchestrator.provenance import TRAIN_CONFIGS_FILE, check_folder, check_train_configs, prepare_folder
from orchestrator.report import write_report
from orchestrator.results import ResultStore
from orchestrator.spec import load_spec
from orchestrator.sweep import SweepOptions, run_sweep
from orchestrator.trials import train_configs
from sila_core.errors import ConfigError, MotionError

SHIPPED_A = REPO_ROOT / "sila_core" / "motion" / "shipped" / "A.parquet"


def _motion_with(tmp_path: Path, name: str, column: str | None = None, values: pa.Array | None = None,
                 meta: dict[bytes, bytes] | None = None) -> Path:
    t = pq.read_table(SHIPPED_A)
    m = dict(t.schema.metadata)
    if column is not None:
        t = t.set_column(t.column_names.index(column), column, values)
    path = tmp_path / name
    pq.write_table(t.replace_schema_metadata({**m, **(meta or {})}), path)
    return path


def _joint() -> str:
    return pq.read_table(SHIPPED_A).column_names[1]


@pytest.mark.parametrize("kind", ["string column", "list column", "text duration", "digits", "brackets", "tiny duration"])
def test_damaged_motions_are_one_line_errors_naming_the_file(tmp_path: Path, kind: str):
    n = len(pq.read_table(SHIPPED_A))
    frame = [0.03, 0, 0.9, 0, 1, 0, 0, 0] + [0.5] * 15
    if kind == "string column":
        path = _motion_with(tmp_path, "m.parquet", _joint(), pa.array(["x"] * n))
    elif kind == "list column":
        path = _motion_with(tmp_path, "m.parquet", _joint(), pa.array([[1.0]] * n))
    elif kind == "text duration":
        path = _motion_with(tmp_path, "m.parquet", meta={b"sila.frame_duration": b"fast"})
    elif kind == "tiny duration":
        path = _motion_with(tmp_path, "m.parquet", meta={b"sila.frame_duration": b"1e-300"})
    elif kind == "digits":
        path = tmp_path / "m.json"
        path.write_text(json.dumps({"Frames": [frame, frame]}).replace("0.9", "9" * 5000, 1))
    else:
        path = tmp_path / "m.json"
        path.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(MotionError) as err:
        load_motion_file(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: ") and "\n" not in msg and "expected" in msg and len(msg) < 400


def test_an_edited_copy_of_a_shipped_motion_is_reported_under_its_own_path(tmp_path: Path):
    values = pq.read_table(SHIPPED_A).column(_joint()).to_numpy().copy()
    values[2] = np.nan
    path = _motion_with(tmp_path, "my_A.parquet", _joint(), pa.array(values))
    with pytest.raises(MotionError) as err:
        load_motion_file(path)
    assert str(err.value).startswith(f"{path}: 1 angle value(s) are NaN")
    assert "sila_core.motion.letters" not in str(err.value)  # the embedded source text of the original


def test_a_nan_score_is_an_error_with_no_output_and_no_recording(tmp_path: Path, capsys, monkeypatch):
    path = _motion_with(tmp_path, "m.parquet", meta={b"sila.frame_duration": b"1e-300"})
    monkeypatch.chdir(tmp_path)
    rc = main(["evaluate", str(path), "--steps", "20", "--json", "--record", "newdir/x.rrd"])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1 and "frame duration" in err
    assert not (tmp_path / "newdir").exists()


@pytest.mark.parametrize("argv", [["--kp", "1e308"], ["--kd", "nan"], ["--steps", "0"]])
def test_evaluate_numbers_are_checked_by_argparse(argv, capsys):
    assert main(["evaluate", str(SHIPPED_A), *argv]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.parametrize(("algo", "key", "value"), [
    ("ppo", "n_steps", 1), ("ppo", "gamma", float("inf")), ("ppo", "clip_range", -1.0),
    ("ppo", "max_grad_norm", -1.0), ("sac", "ent_coef", -1.0), ("ppo", "learning_rate", 0.0),
])
def test_sb3_values_sb3_rejects_are_refused_in_the_spec_by_key(algo, key, value):
    doc = tiny_hp("hp-bad")
    doc["hyperparameter"]["algo"] = algo
    doc["hyperparameter"]["train"]["algo_params"] = {key: value}
    doc["hyperparameter"]["space"] = {"n_epochs": {"choices": [1, 2]}}
    with pytest.raises(ConfigError, match=rf"^hyperparameter\.train\.algo_params\.{key}: .*expected"):
        spec_of(doc)


def test_train_refuses_sb3_values_and_big_seeds_before_writing(tmp_path: Path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for argv in (["--set", "n_steps=1"], ["--set", "gamma=Infinity"], ["--algo", "sac", "--set", "ent_coef=-1"]):
        assert main(["train", str(SHIPPED_A), "--steps", "64", "--no-progress", *argv]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "--set" in err
    assert main(["train", str(SHIPPED_A), "--seed", "4294967296"]) == 2
    assert list(tmp_path.iterdir()) == []


def _finished_folder(tmp_path: Path, name: str) -> Path:
    """A sweep folder with one real row (written by ResultStore), as `query` and `report` read it."""
    from orchestrator.results import TrialRecord, utc_now

    folder = tmp_path / name
    folder.mkdir()
    now = utc_now()
    ResultStore(folder).add(TrialRecord(name, "pd_tuning", "bound-1", "b1-0000", "complete", now, now,
                                        {"kp": 0.5, "kd": 0.5, "objective": 1.0}))
    return folder


def test_query_is_read_only(tmp_path: Path, monkeypatch):
    folder = _finished_folder(tmp_path, "sw")
    monkeypatch.chdir(tmp_path)
    assert query(folder, "SELECT count(*) AS n FROM trials")["n"].tolist() == [1]
    assert query(folder, "WITH t AS (SELECT * FROM trials) SELECT count(*) AS n FROM t")["n"].tolist() == [1]
    for sql in ("COPY trials TO 'x.csv'", "ATTACH 'y.db' AS y", "SELECT * FROM read_csv('/etc/passwd')",
                "SET enable_external_access = true", f"SELECT * FROM '{folder}/trials.parquet'",
                "CREATE TABLE z (a INT)", "DELETE FROM trials", "INSERT INTO trials SELECT * FROM trials",
                "SELECT 1; DROP TABLE trials", "WITH t AS (SELECT 1) INSERT INTO trials SELECT * FROM trials"):
        with pytest.raises(ConfigError, match="query failed"):
            query(folder, sql)
    assert query(folder, "SELECT count(*) AS n FROM trials")["n"].tolist() == [1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sw"]


def test_foreign_and_truncated_tables_are_not_trusted(tmp_path: Path):
    folder = _finished_folder(tmp_path, "sw")
    (folder / "trials.parquet").write_bytes(SHIPPED_A.read_bytes())  # a motion table under the results' name
    for read in (lambda: ResultStore(folder), lambda: write_report(folder), lambda: query(folder, "SELECT 1")):
        with pytest.raises(ConfigError, match="not a SiLa trials table"):
            read()
    (folder / "trials.parquet").write_bytes(SHIPPED_A.read_bytes()[:200])
    with pytest.raises(ConfigError, match="not a readable Parquet file"):
        write_report(folder)
    assert not list(folder.glob("*.png")) and not (folder / "report.md").exists()


def test_the_same_spec_copied_elsewhere_is_the_same_sweep(tmp_path: Path):
    doc = tiny_pd("pd-copy")
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first, copy = load_spec(write_spec(tmp_path / "a", doc)), load_spec(write_spec(tmp_path / "b", doc))
    folder = tmp_path / "out" / "pd-copy"
    prepare_folder(first, folder, {})
    assert check_folder(copy, folder) is True
    other = load_spec(write_spec(tmp_path / "b", {**doc, "seed": 3}))
    with pytest.raises(ConfigError, match=r"different spec \(seed differs\)"):
        check_folder(other, folder)


def test_a_folder_from_before_train_configs_is_checked_against_its_models(tmp_path: Path):
    doc = {"name": "g", "kind": "grid", "seed": 0, "grid": {"letters": ["A"], "motions": "shipped", "algos": ["ppo"],
                                                           "train": {"ppo": {"preset": "paper-tuned"}}}}
    spec = spec_of(doc)
    configs = train_configs(spec)
    folder = tmp_path / "g"
    model = folder / "models" / "A-ppo-s0"
    model.mkdir(parents=True)
    # A config.json as an older SiLa wrote it: its own seed, no field added since.
    old = {**configs["grid.train.ppo"], "seed": 0}
    del old["async_rollouts"]
    (model / "config.json").write_text(json.dumps(old))
    (folder / "models" / "B-ppo-s0").mkdir()
    (folder / "models" / "B-ppo-s0" / "config.json").write_text('{"algo": "ppo", "total_')  # cut short: no say
    check_train_configs(folder, configs)
    old["algo_params"] = {**old["algo_params"], "n_epochs": 10}
    (model / "config.json").write_text(json.dumps(old))
    with pytest.raises(ConfigError, match=r"now resolves to algo_params.n_epochs=5, but this sweep's trials ran "
                                          r"with algo_params.n_epochs=10; expected the same training config"):
        check_train_configs(folder, configs)
    (folder / TRAIN_CONFIGS_FILE).write_text("[1, 2")
    with pytest.raises(ConfigError, match=r"train_configs.json: not readable, expected the train_configs.json"):
        check_train_configs(folder, configs)


def test_feasibility_is_checked_before_anything_is_written(ray_local, tmp_path: Path):  # noqa: F811
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ConfigError, match="is a file, expected a folder"):
        run_sweep(spec_of(tiny_pd("pd-f")), SweepOptions(out_root=blocker / "sub", quiet=True))
    doc = tiny_pd("pd-cpus")
    doc["execution"]["num_cpus_per_trial"] = 64
    t0 = time.monotonic()
    with pytest.raises(ConfigError, match=r"^execution\.num_cpus_per_trial: 64, expected at most 2"):
        run_sweep(spec_of(doc), SweepOptions(out_root=tmp_path, quiet=True))
    assert time.monotonic() - t0 < 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_a_failed_resume_changes_nothing_and_a_resume_cleans_partial_recordings(ray_local, tmp_path: Path):  # noqa: F811
    spec = spec_of(tiny_pd("pd-res", bounds=[1], trials_per_bound=2, steps=20))
    run_sweep(spec, SweepOptions(out_root=tmp_path, quiet=True))
    folder = tmp_path / "pd-res"
    leftover = folder / "recordings" / ".b1-0000.rrd.0123456789ab.partial"
    leftover.parent.mkdir(exist_ok=True)
    leftover.write_bytes(b"half a recording")
    run_sweep(spec, SweepOptions(out_root=tmp_path, quiet=True))
    assert not leftover.exists()
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    (folder / "study.db").write_bytes(b"\x00" * 4096)
    before["study.db"] = (folder / "study.db").read_bytes()
    with pytest.raises(ConfigError, match="study.db: not a readable Optuna study"):
        run_sweep(spec, SweepOptions(out_root=tmp_path, quiet=True))
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before  # provenance.json too


def test_unreachable_addresses_fail_fast_with_one_line(tmp_path: Path):
    spec = write_spec(tmp_path, tiny_pd("pd-addr"))
    with pytest.raises(ConfigError, match="cannot reach 127.0.0.1:1"):
        ray_backend.probe("127.0.0.1:1")
    for address in ("127.0.0.1:1", "ray://127.0.0.1:1"):
        t0 = time.monotonic()
        done = subprocess.run([sys.executable, "-m", "orchestrator.cli", "sweep", str(spec), "--out-root",
                               str(tmp_path / "out"), "--quiet", "--address", address],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and time.monotonic() - t0 < 30
        assert len(done.stderr.strip().splitlines()) == 1 and "cannot reach" in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("motion", ["random:abc", "random:" + "9" * 50])
def test_a_bad_random_seed_fails_before_ray_starts(tmp_path: Path, motion: str):
    with pytest.raises(ConfigError, match="expected random:SEED"):
        run_sweep(spec_of(tiny_hp("hp-seed", motion=motion)), SweepOptions(out_root=tmp_path, quiet=True))
    assert list(tmp_path.iterdir()) == []
