"""benchmarks/learning.py's bookkeeping: --resume keeps the runs it does not repeat."""

from __future__ import annotations

import importlib.util
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import SimpleNamespace

import pyarrow as pa
import pyarrow.parquet as pq

from sila_core.learning import CurvePoint

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "learning.py"


def _bench():
    spec = importlib.util.spec_from_file_location("learning_benchmark", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _stored_run(bench, letter: str, algo: str, seed: int, args) -> tuple[dict, list[dict]]:
    # A two-evaluation curve, enough for every column of the table.
    curve = [CurvePoint(0, 1.0, 1900.0, {}, 0.5), CurvePoint(10_000, 30.0, 1960.0 + seed, {}, 0.5)]
    row, rows = bench.summarise(letter, algo, seed, curve, 1900.0, 60.0 * args.minutes)
    row.update({"minutes": args.minutes, "config_sha": bench.config_sha(bench.run_config(algo, seed, args)),
                "git_commit": None})
    return row, rows


def test_resume_with_a_narrower_selection_keeps_the_other_runs(tmp_path, monkeypatch) -> None:
    bench = _bench()
    args = SimpleNamespace(n_envs=None, preset="fast", max_steps=5_000_000, eval_every=10_000, minutes=10.0, self_collision="on")
    runs, curves = [], []
    for letter, algo in (("A", "ppo"), ("B", "ppo"), ("B", "sac")):
        row, rows = _stored_run(bench, letter, algo, 0, args)
        runs.append(row)
        curves += rows
    pq.write_table(pa.Table.from_pylist(runs), tmp_path / "learning_runs.parquet")
    pq.write_table(pa.Table.from_pylist(curves), tmp_path / "learning_curves.parquet")
    # Nothing to train: A/ppo/seed 0 is stored with the config this invocation would use.
    monkeypatch.setattr(bench, "evaluate_retargeting", lambda motion, **_: SimpleNamespace(total=1900.0))
    monkeypatch.setattr(bench, "load_motion", lambda path: None)
    monkeypatch.setattr(bench, "run_one", lambda *a: (_ for _ in ()).throw(AssertionError("trained a stored run")))
    # The lookahead column: scored per letter whose motion file exists (only A's here).
    motions = tmp_path / "motions"
    motions.mkdir()
    (motions / "A.txt").write_text("")
    monkeypatch.setattr(bench, "evaluate_lookahead", lambda motion, **_: SimpleNamespace(total=1970.0))
    monkeypatch.setattr(sys, "argv", ["learning.py", "--letters", "A", "--algos", "ppo", "--seeds", "0", "--resume",
                                      "--out", str(tmp_path), "--motion-dir", str(motions)])
    bench.main()
    kept = pq.read_table(tmp_path / "learning_runs.parquet").to_pylist()
    assert sorted((r["letter"], r["algo"], r["seed"]) for r in kept) == [("A", "ppo", 0), ("B", "ppo", 0), ("B", "sac", 0)]
    assert kept == sorted(runs, key=bench.run_order)  # carried through unchanged
    assert len(pq.read_table(tmp_path / "learning_curves.parquet")) == len(curves)
    table = pq.read_table(tmp_path / "learning_table.parquet").to_pylist()
    assert [r["letter"] for r in table] == ["A", "B"] and table[1]["sac_median"] == 1960.0
    assert table[0]["lookahead"] == 1970.0 and table[1]["lookahead"] is None
    assert table[1]["sac_untrained_median"] == 1900.0  # the step-0 evaluation, apart from what learning added


def test_resume_reuses_a_run_whose_config_json_resolves_to_the_same_config(tmp_path, monkeypatch) -> None:
    # Rows written before a TrainConfig field existed hash differently; their config.json, resolved
    # through today's defaults, is what decides. A config.json for another config is not reused.
    bench = _bench()
    args = SimpleNamespace(n_envs=None, preset="fast", max_steps=5_000_000, eval_every=10_000, minutes=10.0, self_collision="on")
    runs, curves = [], []
    for seed in (0, 1):
        row, rows = _stored_run(bench, "A", "ppo", seed, args)
        row["config_sha"] = "from-older-code"
        runs.append(row)
        curves += rows
        config = bench.run_config("ppo", seed if seed == 0 else 7, args).to_dict()
        del config["checkpoint_best"]  # as if written before the field existed (its default applies)
        folder = bench.run_folder(SimpleNamespace(out=tmp_path, preset="fast", self_collision="on"), "A", "ppo", seed)
        folder.mkdir(parents=True)
        (folder / "config.json").write_text(bench.json.dumps(config))
    pq.write_table(pa.Table.from_pylist(runs), tmp_path / "learning_runs.parquet")
    pq.write_table(pa.Table.from_pylist(curves), tmp_path / "learning_curves.parquet")
    trained = []

    def fake_run_one(letter, algo, seed, retarget, a):
        trained.append((letter, algo, seed))
        return runs[seed], [c for c in curves if c["seed"] == seed]

    monkeypatch.setattr(bench, "evaluate_retargeting", lambda motion, **_: SimpleNamespace(total=1900.0))
    monkeypatch.setattr(bench, "load_motion", lambda path: None)
    monkeypatch.setattr(bench, "run_one", fake_run_one)
    monkeypatch.setattr(bench, "evaluate_lookahead", lambda motion, **_: SimpleNamespace(total=1970.0))
    # Threads instead of spawned processes: the fake run_one cannot be pickled.
    monkeypatch.setattr(bench.concurrent.futures, "ProcessPoolExecutor",
                        lambda max_workers, mp_context: ThreadPoolExecutor(max_workers))
    monkeypatch.setattr(sys, "argv", ["learning.py", "--letters", "A", "--algos", "ppo", "--seeds", "0", "1",
                                      "--resume", "--out", str(tmp_path)])
    bench.main()
    assert trained == [("A", "ppo", 1)]  # seed 1's config.json holds seed 7: another config


def test_retabulate_of_a_folder_without_tables_exits_2(tmp_path, monkeypatch, capsys) -> None:
    bench = _bench()
    monkeypatch.setattr(sys, "argv", ["learning.py", "--retabulate", "--out", str(tmp_path / "nowhere")])
    try:
        bench.main()
    except SystemExit as exc:
        assert exc.code == 2
    else:
        raise AssertionError("--retabulate of a missing folder did not exit")
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "learning_runs.parquet not found" in err

