"""Bad-input campaign: run every `sila-orchestrate` subcommand on inputs it must refuse, and check
that each refusal is clean.

`extract` and `capture` run with --quiet: without it they print progress lines to stderr before
any result, by design.

The cases cover the spec, the motion and policy files, the numbers on the command line, output
paths (unwritable, special, existing files without --overwrite, a run folder that holds a run),
folders another writer holds (a live holder process keeps the lock while the case runs), and SQL
that would write.

Clean = exit status 2, stderr exactly one line (naming the thing and what was expected), no
traceback, and nothing created, changed or removed in the case's folder (where default outputs
land) or in the shared inputs. Each case runs the real CLI in a subprocess, in its own fresh folder.

    python benchmarks/bad_inputs.py            # all cases, 2 at a time; prints the table and the unclean ones
    python benchmarks/bad_inputs.py -k sweep   # only cases whose name contains "sweep"
    python benchmarks/bad_inputs.py --json out.json

Exit status: 0 when every case is clean, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import yaml

REPO = Path(__file__).resolve().parents[1]
SHIPPED_A = REPO / "sila_core" / "motion" / "shipped" / "A.parquet"
CASE_TIMEOUT_S = 90  # a hang guard (--timeout): a clean refusal takes seconds, a minute on a loaded host
# The template training (one PPO rollout of 64 steps) and the cases that must meet the same config.
TINY_TRAIN = ["--steps", "64", "--n-envs", "1", "--env-workers", "0", "--no-async-rollouts", "--hidden", "16",
              "--set", "n_steps=64", "--set", "batch_size=32", "--set", "n_epochs=1", "--no-progress"]


@dataclass
class Case:
    name: str
    args: list[str]  # after `sila-orchestrate`; "{in}" is the inputs folder, "{case}" the case's own folder
    setup: Callable[[Path], None] | None = None  # builds damaged things inside the case folder


@dataclass
class Outcome:
    case: Case
    rc: int | None
    stderr: str
    seconds: float
    changed: list[str]

    @property
    def traceback(self) -> bool:
        return "Traceback (most recent call last)" in self.stderr

    @property
    def one_line(self) -> bool:
        return len(self.stderr.strip().splitlines()) == 1

    @property
    def clean(self) -> bool:
        return self.rc == 2 and self.one_line and not self.traceback and not self.changed


# ---- inputs ----------------------------------------------------------------------------------------
def _motion_table() -> pa.Table:
    return pq.read_table(SHIPPED_A)


def _write_with(path: Path, table: pa.Table) -> None:
    pq.write_table(table, path)


def make_inputs(d: Path) -> None:
    d.mkdir(parents=True, exist_ok=True)
    t = _motion_table()
    meta = dict(t.schema.metadata or {})
    joint = [n for n in t.column_names if n != "time"][0]

    def with_column(name: str, arr: pa.Array) -> pa.Table:
        i = t.column_names.index(name)
        return t.set_column(i, name, arr).replace_schema_metadata(meta)

    _write_with(d / "joint_str.parquet", with_column(joint, pa.array([f"x{i}" for i in range(len(t))])))
    _write_with(d / "joint_list.parquet", with_column(joint, pa.array([[1.0, 2.0]] * len(t))))
    _write_with(d / "joint_bool.parquet", with_column(joint, pa.array([True] * len(t))))
    _write_with(d / "time_str.parquet", with_column("time", pa.array(["t"] * len(t))))
    for key, value in (("dur_text", b"fast"), ("dur_nan", b"nan"), ("dur_tiny", b"1e-300"), ("dur_neg", b"-0.03"),
                       ("dur_huge", b"1e300"), ("dur_inf", b"inf")):
        m = {**meta, b"sila.frame_duration": value}
        _write_with(d / f"{key}.parquet", t.replace_schema_metadata(m))
    _write_with(d / "meta_binary.parquet", t.replace_schema_metadata({**meta, b"sila.name": b"\xff\xfe\x00"}))
    nan = t.column(joint).to_numpy().copy()
    nan[3] = np.nan
    _write_with(d / "A_edited_nan.parquet", with_column(joint, pa.array(nan)))  # a user's copy of a shipped motion
    big = t.column(joint).to_numpy() * 0 + 50.0
    _write_with(d / "angles_huge.parquet", with_column(joint, pa.array(big)))
    times = t.column("time").to_numpy().copy()
    with_nan = times.copy()
    with_nan[3] = np.nan
    for key, col in (("time_nan", with_nan), ("time_decreasing", times[::-1]), ("time_zero", times * 0),
                     ("time_uneven", times * 2)):  # uneven: two frame durations apart, not one
        _write_with(d / f"{key}.parquet", with_column("time", pa.array(col)))
    for key, name, value in (("fps_text", b"sila.fps", b"abc"), ("fps_contradicts", b"sila.fps", b"10.0"),
                             ("loop_sideways", b"sila.loop", b"sideways"), ("format_99", b"sila.format", b"sila-motion-99")):
        _write_with(d / f"{key}.parquet", t.replace_schema_metadata({**meta, name: value}))
    (d / "parquet_as.txt").write_bytes(SHIPPED_A.read_bytes())
    (d / "parquet_as.json").write_bytes(SHIPPED_A.read_bytes())
    os.mkfifo(d / "fifo.parquet")  # reading it would wait for a writer forever
    (d / "loop.parquet").symlink_to(d / "loop.parquet")
    (d / "dangling.parquet").symlink_to(d / "nothing.parquet")
    _write_with(d / "missing_joint.parquet", t.drop_columns([joint]).replace_schema_metadata(meta))
    _write_with(d / "one_frame.parquet", t.slice(0, 1).replace_schema_metadata(meta))
    _write_with(d / "no_rows.parquet", t.slice(0, 0).replace_schema_metadata(meta))
    raw = SHIPPED_A.read_bytes()
    (d / "truncated.parquet").write_bytes(raw[: len(raw) // 2])
    (d / "random.parquet").write_bytes(os.urandom(4096))
    (d / "empty.parquet").write_bytes(b"")
    (d / "par1_only.parquet").write_bytes(b"PAR1" + os.urandom(64))
    # DeepMimic JSON
    frame = [0.03, 0, 0.9, 0, 1, 0, 0, 0] + [0.5] * 15
    dm = {"Loop": "wrap", "Frames": [frame, frame, frame]}
    (d / "dm_digits.json").write_text(json.dumps(dm).replace("0.9", "9" * 5000, 1))
    (d / "dm_nested.json").write_text("[" * 200_000 + "]" * 200_000)
    (d / "dm_nested_frames.json").write_text('{"Frames": ' + "[" * 100_000 + "]" * 100_000 + "}")
    (d / "dm_not_json.json").write_text("Frames: nope")
    (d / "dm_binary.json").write_bytes(os.urandom(512))
    (d / "dm_no_frames.json").write_text(json.dumps({"Loop": "wrap"}))
    (d / "dm_list.json").write_text(json.dumps([1, 2, 3]))
    (d / "dm_short_frame.json").write_text(json.dumps({"Frames": [frame[:10], frame[:10]]}))
    (d / "dm_str.json").write_text(json.dumps({"Frames": [frame[:-1] + ["a"], frame]}))
    (d / "dm_null.json").write_text(json.dumps({"Frames": [frame[:-1] + [None], frame]}))
    (d / "dm_one_frame.json").write_text(json.dumps({"Frames": [frame]}))
    (d / "dm_neg_dur.json").write_text(json.dumps({"Frames": [[-1.0] + frame[1:], frame, frame]}))
    (d / "dm_tiny_dur.json").write_text(json.dumps({"Frames": [[1e-300] + frame[1:]] * 3}))
    (d / "dm_nan.json").write_text(json.dumps({"Frames": [frame[:-1] + [float("nan")], frame, frame]}))
    (d / "dm_inf_angle.json").write_text(json.dumps({"Frames": [frame[:-1] + [1e309], frame, frame]}))
    (d / "dm_big_angle.json").write_text(json.dumps({"Frames": [frame[:-1] + [1e300], frame, frame]}))
    (d / "dm_frames_dict.json").write_text(json.dumps({"Frames": {"a": 1}}))
    (d / "dm_loop_obj.json").write_text(json.dumps({"Loop": {"x": [1] * 3}, "Frames": [frame[:5]] * 2}))
    (d / "dm_bool.json").write_text(json.dumps({"Frames": [frame[:-1] + [True], frame, frame]}))
    (d / "dm_loop_sideways.json").write_text(json.dumps({"Loop": "sideways", "Frames": [frame] * 3}))
    (d / "dm_uneven.json").write_text(json.dumps({"Frames": [frame, [0.3] + frame[1:], frame, frame]}))
    (d / "dm_big_int.json").write_text(json.dumps(dm).replace("0.9", "9" * 400, 1))  # overflows float64
    (d / "motion_dir").mkdir(exist_ok=True)
    # recordings
    (d / "text.rrd").write_text("I am text, not a Rerun recording\n")
    (d / "empty.rrd").write_bytes(b"")
    (d / "random.rrd").write_bytes(os.urandom(4096))
    (d / "magic_only.rrd").write_bytes(b"RRF2" + os.urandom(60))
    (d / "folder.rrd").mkdir(exist_ok=True)
    (d / "fake_recordings").mkdir(exist_ok=True)
    (d / "fake_recordings" / "a.rrd").write_text("not a recording\n")
    (d / "a_file").write_text("I am a file, not a folder\n")  # FFmpeg decodes this as one cdgraphics frame
    # policies
    (d / "policy_random.zip").write_bytes(os.urandom(2048))
    with zipfile.ZipFile(d / "policy_empty.zip", "w"):
        pass
    with zipfile.ZipFile(d / "policy_bad_data.zip", "w") as zf:
        zf.writestr("data", "{not json")
        zf.writestr("policy.pth", b"\x00" * 10)
    with zipfile.ZipFile(d / "policy_bad_meta.zip", "w") as zf:
        zf.writestr("data", "{}")
        zf.writestr("policy.pth", b"\x00" * 10)
        zf.writestr("sila_policy.json", "{oops")
    with zipfile.ZipFile(d / "policy_garbage_pth.zip", "w") as zf:
        zf.writestr("data", json.dumps({"policy_class": {":type:": "x", "__module__": "stable_baselines3.ppo.policies"}}))
        zf.writestr("policy.pth", os.urandom(100))
    good = d / "policy_bad_data.zip"
    (d / "policy_truncated.zip").write_bytes(good.read_bytes()[:40])
    # specs
    pd = {"name": "pd-x", "kind": "pd_tuning", "seed": 0, "execution": {"num_cpus_per_trial": 1, "max_concurrent": 1},
          "recordings": "none", "pd_tuning": {"bounds": [1], "trials_per_bound": 2, "steps": 20}}
    (d / "good.yaml").write_text(yaml.safe_dump(pd))
    bomb = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for p, q in zip("abcdefgh", "bcdefghi", strict=True):
        bomb += f"{q}: &{q} [" + ",".join([f"*{p}"] * 9) + "]\n"
    (d / "bomb.yaml").write_text(bomb)
    (d / "recursive.yaml").write_text("a: &a [*a]\n")
    (d / "big.yaml").write_text("name: pd-x\n" + "#" * (1024 * 1024) + "\n")
    (d / "binary.yaml").write_bytes(os.urandom(300))
    (d / "nul.yaml").write_bytes(b"name: pd\x00\x01\x02\n")
    (d / "empty.yaml").write_text("")
    (d / "list.yaml").write_text("- 1\n- 2\n")
    (d / "scalar.yaml").write_text("just text\n")
    (d / "syntax.yaml").write_text("name: [unclosed\nkind: pd_tuning\n")
    (d / "tabs.yaml").write_text("name: pd\n\tkind: pd_tuning\n")
    (d / "pyobj.yaml").write_text("name: !!python/object/apply:os.system ['touch pwned']\nkind: pd_tuning\n")
    (d / "dupkey.yaml").write_text(yaml.safe_dump(pd) + "seed: 3\n")
    (d / "digits.yaml").write_text(yaml.safe_dump(pd) .replace("seed: 0", "seed: " + "9" * 5000))
    (d / "deep.yaml").write_text("name: " + "[" * 50_000 + "]" * 50_000 + "\n")
    (d / "longname.yaml").write_text(yaml.safe_dump({**pd, "name": "x" * 100_000}))
    (d / "longkey.yaml").write_text(yaml.safe_dump({**pd, "k" * 100_000: 1}))


def _spec_variant(name: str, change: Callable[[dict], None]) -> Callable[[Path], None]:
    """A setup that writes spec.yaml in the case folder: pd-x with `change` applied."""
    def setup(case: Path) -> None:
        doc = {"name": "pd-x", "kind": "pd_tuning", "seed": 0,
               "execution": {"num_cpus_per_trial": 1, "max_concurrent": 1}, "recordings": "none",
               "pd_tuning": {"bounds": [1], "trials_per_bound": 2, "steps": 20}}
        change(doc)
        (case / "spec.yaml").write_text(yaml.safe_dump(doc).replace("{in}", str(INPUTS)))
    return setup


def _hp_variant(change: Callable[[dict], None], algo: str = "ppo") -> Callable[[Path], None]:
    def setup(case: Path) -> None:
        doc = {"name": "hp-x", "kind": "hyperparameter", "seed": 0, "recordings": "none",
               "execution": {"num_cpus_per_trial": 1, "max_concurrent": 1},
               "hyperparameter": {"algo": algo, "motion": "random:3", "trials": 2, "seeds": [0],
                                  "train": {"total_steps": 128, "n_envs": 1, "hidden_sizes": [16],
                                            "algo_params": {}},
                                  "space": {"learning_rate": {"low": 1e-5, "high": 1e-3}}}}
        change(doc["hyperparameter"])
        (case / "spec.yaml").write_text(yaml.safe_dump(doc).replace("{in}", str(INPUTS)))
    return setup


def _raw_spec(text: str) -> Callable[[Path], None]:
    def setup(case: Path) -> None:
        (case / "spec.yaml").write_text(text)
    return setup


def _set(path: str, value: object) -> Callable[[dict], None]:
    def change(doc: dict) -> None:
        keys = path.split(".")
        node = doc
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return change


def _sweep_folder(damage: Callable[[Path], None] | None) -> Callable[[Path], None]:
    """Copy the real finished sweep (made once by `main`) into the case folder, then damage it."""
    def setup(case: Path) -> None:
        shutil.copytree(SWEEP_TEMPLATE, case / "out" / "pd-x")
        shutil.copy(INPUTS / "good.yaml", case / "spec.yaml")
        if damage is not None:
            damage(case / "out" / "pd-x")
    return setup


def _overwrite(name: str, data: bytes | Callable[[Path], bytes]) -> Callable[[Path], None]:
    def damage(folder: Path) -> None:
        (folder / name).write_bytes(data(folder) if callable(data) else data)
    return damage


INPUTS = Path()
SWEEP_TEMPLATE = Path()
TRAIN_TEMPLATE = Path()
FAKE_PORT = 0
HOLDERS: dict[Path, subprocess.Popen] = {}  # case folder -> the process that holds a lock in it


def _hold_lock(relative: str, then: Callable[[Path], None] | None = None) -> Callable[[Path], None]:
    """A setup: another live process takes the lock of `case/relative` (created) and keeps it
    until the case has run, as a concurrent sweep or training would."""
    def setup(case: Path) -> None:
        if then is not None:
            then(case)
        folder = case / relative
        folder.mkdir(parents=True, exist_ok=True)
        code = ("import sys, time\nfrom sila_core.util.lock import FolderLock\n"
                "lock = FolderLock(sys.argv[1])\nprint('held', flush=True)\ntime.sleep(600)\n")
        env = {**os.environ, "PYTHONPATH": str(REPO)}
        proc = subprocess.Popen([sys.executable, "-c", code, str(folder)], stdout=subprocess.PIPE, text=True, env=env)
        if proc.stdout is None or proc.stdout.readline().strip() != "held":
            raise SystemExit(f"the lock holder for {folder} did not start")
        HOLDERS[case] = proc
    return setup


def _existing(*names: str) -> Callable[[Path], None]:
    """A setup: files the user already has under the names the case writes to."""
    def setup(case: Path) -> None:
        for name in names:
            (case / name).parent.mkdir(parents=True, exist_ok=True)
            (case / name).write_bytes(b"the user's own file, not to be overwritten\n")
    return setup


def _finished_run(case: Path) -> None:
    shutil.copytree(TRAIN_TEMPLATE, case / "run")


def _silent_server() -> int:
    """A TCP port that accepts connections and never answers: reachable, but not Ray."""
    import socket
    import threading

    server = socket.socket()
    server.bind(("0.0.0.0", 0))
    server.listen(64)
    held: list[socket.socket] = []
    threading.Thread(target=lambda: [held.append(server.accept()[0]) for _ in iter(int, 1)], daemon=True).start()
    return server.getsockname()[1]


def cases() -> list[Case]:
    i = "{in}"
    spec = "spec.yaml"
    out = ["--out-root", "out", "--quiet"]
    c: list[Case] = []

    def add(name: str, args: list[str], setup: Callable[[Path], None] | None = None) -> None:
        c.append(Case(name, args, setup))

    # ---- sweep: the spec file itself
    for f in ("nope.yaml", "motion_dir", "bomb.yaml", "recursive.yaml", "big.yaml", "binary.yaml", "nul.yaml",
              "empty.yaml", "list.yaml", "scalar.yaml", "syntax.yaml", "tabs.yaml", "pyobj.yaml", "dupkey.yaml",
              "digits.yaml", "deep.yaml", "longname.yaml", "longkey.yaml", "joint_str.parquet"):
        add(f"sweep spec {f}", ["sweep", f"{i}/{f}", *out])
    # ---- sweep: values
    pd_changes = {
        "unknown key": _set("colour", "red"), "no name": lambda d: d.pop("name"), "no kind": lambda d: d.pop("kind"),
        "kind bogus": _set("kind", "bogus"), "name with slash": _set("name", "a/b"), "name ..": _set("name", ".."),
        "seed -1": _set("seed", -1), "seed 1e41 text": _set("seed", "1e41"), "seed 10**41": _set("seed", 10**41),
        "seed 2**32": _set("seed", 2**32), "seed true": _set("seed", True), "seed 1.5": _set("seed", 1.5),
        "cpus 0": _set("execution.num_cpus_per_trial", 0), "cpus -1": _set("execution.num_cpus_per_trial", -1),
        "cpus 64": _set("execution.num_cpus_per_trial", 64), "cpus text": _set("execution.num_cpus_per_trial", "x"),
        "cpus inf": _set("execution.num_cpus_per_trial", float("inf")),
        "max_concurrent 0": _set("execution.max_concurrent", 0),
        "max_concurrent 10**12": _set("execution.max_concurrent", 10**12),
        "bounds empty": _set("pd_tuning.bounds", []), "bounds 0": _set("pd_tuning.bounds", [0]),
        "bounds -1": _set("pd_tuning.bounds", [-1]), "bounds dup": _set("pd_tuning.bounds", [1, 1]),
        "bounds text": _set("pd_tuning.bounds", ["a"]), "bounds inf": _set("pd_tuning.bounds", [float("inf")]),
        "bounds 1e308": _set("pd_tuning.bounds", [1e308]), "bounds scalar": _set("pd_tuning.bounds", 5),
        "trials_per_bound 0": _set("pd_tuning.trials_per_bound", 0),
        "trials_per_bound 1e41": _set("pd_tuning.trials_per_bound", 10**41),
        "trials_per_bound 1e41 text": _set("pd_tuning.trials_per_bound", "1e41"),
        "steps 0": _set("pd_tuning.steps", 0), "steps 1e9": _set("pd_tuning.steps", 10**9),
        "motion_seed -1": _set("pd_tuning.motion_seed", -1), "motion_seed 2**40": _set("pd_tuning.motion_seed", 2**40),
        "two sections": _set("grid", {"letters": ["A"]}), "recordings bogus": _set("recordings", "some"),
        "trial_delay 1e6": _set("testing.trial_delay_s", 1e6), "inject mode bogus": _set("testing.inject_failure.mode", "x"),
        "execution list": _set("execution", [1, 2]), "pd_tuning null kind": lambda d: d.pop("pd_tuning"),
    }
    for name, change in pd_changes.items():
        add(f"sweep pd {name}", ["sweep", spec, *out], _spec_variant(name, change))
    hp_changes = {
        "n_steps=1": _set("train.algo_params.n_steps", 1), "gamma inf": _set("train.algo_params.gamma", float("inf")),
        "gamma 2": _set("train.algo_params.gamma", 2.0), "clip_range -1": _set("train.algo_params.clip_range", -1.0),
        "max_grad_norm -1": _set("train.algo_params.max_grad_norm", -1.0),
        "learning_rate 0": _set("train.algo_params.learning_rate", 0.0),
        "batch_size 1": _set("train.algo_params.batch_size", 1), "unknown algo param": _set("train.algo_params.zeta", 1),
        "space unknown": _set("space.zeta", {"low": 0, "high": 1}),
        "space low>high": _set("space.learning_rate", {"low": 1.0, "high": 0.1}),
        "space log low 0": _set("space.learning_rate", {"low": 0.0, "high": 0.1, "log": True}),
        "space gamma high 2": _set("space.gamma", {"low": 0.9, "high": 2.0}),
        "space n_steps choices 1": _set("space.n_steps", {"choices": [1, 64]}),
        "space clip low -1": _set("space.clip_range", {"low": -1.0, "high": 0.2}),
        "space choices and low": _set("space.gamma", {"choices": [0.9], "low": 0.1, "high": 0.2}),
        "space empty": _set("space", {}), "space n_epochs 1.5": _set("space.n_epochs", {"choices": [1.5]}),
        "motion missing": _set("motion", "nothere.parquet"), "motion random:abc": _set("motion", "random:abc"),
        "motion random huge": _set("motion", "random:" + "9" * 50),
        "motion truncated": _set("motion", f"{i}/truncated.parquet"),
        "motion joint_str": _set("motion", f"{i}/joint_str.parquet"),
        "motion dm_digits": _set("motion", f"{i}/dm_digits.json"),
        "motion tiny duration": _set("motion", f"{i}/dur_tiny.parquet"),
        "preset bogus": _set("train.preset", "turbo"), "overrides bogus": _set("train.overrides", {"zeta": 1}),
        "total_steps 0": _set("train.total_steps", 0), "hidden 0": _set("train.hidden_sizes", [0]),
        "seeds dup": _set("seeds", [0, 0]), "seeds 2**33": _set("seeds", [2**33]), "trials 0": _set("trials", 0),
        "pruner bogus": _set("pruner.kind", "maybe"), "algo bogus": _set("algo", "dqn"),
    }
    for name, change in hp_changes.items():
        add(f"sweep hp {name}", ["sweep", spec, *out], _hp_variant(change))
    sac_changes = {"ent_coef -1": _set("train.algo_params.ent_coef", -1.0),
                   "ent_coef auto_x": _set("train.algo_params.ent_coef", "auto_x"),
                   "tau 0": _set("train.algo_params.tau", 0.0), "buffer_size 0": _set("train.algo_params.buffer_size", 0),
                   "train_freq 0": _set("train.algo_params.train_freq", 0)}
    for name, change in sac_changes.items():
        add(f"sweep sac {name}", ["sweep", spec, *out], _hp_variant(change, "sac"))
    add("sweep grid letters bad", ["sweep", spec, *out], _raw_spec(
        "name: g\nkind: grid\ngrid: {letters: ['A/B'], seeds: [0], algos: [ppo]}\n"))
    add("sweep grid motions missing", ["sweep", spec, *out], _raw_spec(
        "name: g\nkind: grid\ngrid: {letters: [A], motions: nowhere, seeds: [0], algos: [ppo]}\n"))
    add("sweep grid algo bogus", ["sweep", spec, *out], _raw_spec(
        "name: g\nkind: grid\ngrid: {letters: [A], seeds: [0], algos: [dqn]}\n"))
    # ---- sweep: options and environment
    good = f"{i}/good.yaml"
    add("sweep address 127.0.0.1:1", ["sweep", good, *out, "--address", "127.0.0.1:1"])
    add("sweep address ray://127.0.0.1:1", ["sweep", good, *out, "--address", "ray://127.0.0.1:1"])
    add("sweep address auto no cluster", ["sweep", good, *out, "--address", "auto"])
    add("sweep address not Ray (a silent TCP server)", ["sweep", good, *out, "--address", "127.0.0.1:{fake}"])
    add("sweep address garbage", ["sweep", good, *out, "--address", "not an address"])
    add("sweep address port 99999", ["sweep", good, *out, "--address", "127.0.0.1:99999"])
    add("sweep address unresolvable", ["sweep", good, *out, "--address", "no-such-host.invalid:6379"])
    add("sweep out-root under a file", ["sweep", good, "--out-root", f"{i}/a_file/sub", "--quiet"])
    add("sweep out-root is a file", ["sweep", good, "--out-root", f"{i}/a_file", "--quiet"])
    add("sweep out-root unwritable", ["sweep", good, "--out-root", "/proc/sila", "--quiet"])
    add("sweep max-concurrent 0", ["sweep", good, *out, "--max-concurrent", "0"])
    add("sweep max-concurrent text", ["sweep", good, *out, "--max-concurrent", "many"])
    add("sweep recordings bogus", ["sweep", good, *out, "--recordings", "some"])
    add("sweep no spec", ["sweep"])
    # ---- sweep: an existing (real) sweep folder, damaged
    add("sweep resume other spec", ["sweep", spec, *out],
        lambda case: (_sweep_folder(None)(case), (case / spec).write_text(
            (INPUTS / "good.yaml").read_text().replace("seed: 0", "seed: 5"))))
    add("sweep resume corrupt study.db", ["sweep", spec, *out], _sweep_folder(_overwrite("study.db", os.urandom(8192))))
    add("sweep resume empty study.db", ["sweep", spec, *out], _sweep_folder(_overwrite("study.db", b"")))
    add("sweep resume study.db missing", ["sweep", spec, *out], _sweep_folder(lambda f: (f / "study.db").unlink()))
    add("sweep resume motion as trials", ["sweep", spec, *out],
        _sweep_folder(_overwrite("trials.parquet", SHIPPED_A.read_bytes())))
    add("sweep resume truncated trials", ["sweep", spec, *out],
        _sweep_folder(_overwrite("trials.parquet", lambda f: (f / "trials.parquet").read_bytes()[:300])))
    add("sweep resume wrong schema curves", ["sweep", spec, *out],
        _sweep_folder(_overwrite("curves.parquet", SHIPPED_A.read_bytes())))
    add("sweep resume spec.yaml binary", ["sweep", spec, *out], _sweep_folder(_overwrite("spec.yaml", os.urandom(200))))
    add("sweep resume provenance broken", ["sweep", spec, *out], _sweep_folder(_overwrite("provenance.json", b"{")))
    add("sweep folder without spec.yaml", ["sweep", spec, *out], _sweep_folder(lambda f: (f / "spec.yaml").unlink()))
    add("sweep folder is a file", ["sweep", spec, *out],
        lambda case: ((case / "out").mkdir(), (case / "out" / "pd-x").write_text("x"),
                      shutil.copy(INPUTS / "good.yaml", case / spec)))

    add("sweep folder held by another sweep", ["sweep", spec, *out], _hold_lock("out/pd-x", _sweep_folder(None)))
    add("sweep new folder held by another sweep", ["sweep", good, *out], _hold_lock("out/pd-x"))

    # ---- train
    m = f"{i}/dur_tiny.parquet"
    a = str(SHIPPED_A)
    for f in ("nope.parquet", "motion_dir", "joint_str.parquet", "joint_list.parquet", "time_str.parquet",
              "dur_text.parquet", "dm_digits.json", "dm_nested.json", "A_edited_nan.parquet", "truncated.parquet",
              "empty.parquet", "dur_tiny.parquet", "time_nan.parquet", "time_decreasing.parquet", "fps_text.parquet",
              "loop_sideways.parquet", "parquet_as.txt", "fifo.parquet"):
        add(f"train motion {f}", ["train", f"{i}/{f}", "--steps", "64", "--no-progress"])
    train_args = {
        "seed 2**32": ["--seed", "4294967296"], "seed -1": ["--seed", "-1"], "seed text": ["--seed", "x"],
        "steps 0": ["--steps", "0"], "steps 1e30": ["--steps", "1" + "0" * 30], "n-envs 0": ["--n-envs", "0"],
        "n-envs 1000": ["--n-envs", "1000"], "eval-every 0": ["--eval-every", "0"], "hidden text": ["--hidden", "a,b"],
        "hidden 0": ["--hidden", "0"], "hidden -5": ["--hidden", "64,-5"], "algo bogus": ["--algo", "dqn"],
        "preset bogus": ["--preset", "turbo"], "set no =": ["--set", "gamma"], "set unknown": ["--set", "zeta=1"],
        "set n_steps=1": ["--set", "n_steps=1"], "set gamma=Infinity": ["--set", "gamma=Infinity"],
        "set gamma=NaN": ["--set", "gamma=NaN"], "set clip_range=-1": ["--set", "clip_range=-1"],
        "set max_grad_norm=-1": ["--set", "max_grad_norm=-1"], "set learning_rate=-1": ["--set", "learning_rate=-1"],
        "set batch_size=1": ["--set", "batch_size=1"], "set n_epochs=0.5": ["--set", "n_epochs=0.5"],
        "set gamma digits": ["--set", "gamma=" + "9" * 5000], "set ent_coef text": ["--set", "ent_coef=lots"],
        "sac ent_coef=-1": ["--algo", "sac", "--set", "ent_coef=-1"],
        "sac tau=2": ["--algo", "sac", "--set", "tau=2"], "out under a file": ["--out", f"{i}/a_file/run"],
        "out is a file": ["--out", f"{i}/a_file"], "record bad suffix": ["--record", "x.txt"],
        "record under a file": ["--record", f"{i}/a_file/x.rrd"],
    }
    for name, extra in train_args.items():
        add(f"train {name}", ["train", a, "--steps", "64", "--no-progress", *extra])
    add("train bad motion, record newdir", ["train", m, "--steps", "64", "--record", "newdir/x.rrd"])
    tr = ["train", a, "--steps", "64", "--no-progress"]
    add("train out /proc/x", [*tr, "--out", "/proc/x"])
    add("train out a/b/c under /proc", [*tr, "--out", "/proc/a/b/c"])
    add("train record /proc/x.rrd", [*tr, "--record", "/proc/x.rrd"])
    add("train record is a FIFO", [*tr, "--record", "fifo.rrd"], lambda case: os.mkfifo(case / "fifo.rrd"))
    add("train out holds a finished run", [*tr, "--seed", "5", "--out", "run"], _finished_run)
    add("train out holds a run, same config", [*tr, "--out", "run"], _finished_run)
    add("train resume a finished run", ["train", a, *TINY_TRAIN, "--out", "run", "--resume"], _finished_run)
    add("train resume another config", [*tr, "--seed", "5", "--out", "run", "--resume"], _finished_run)
    add("train resume missing folder", [*tr, "--out", "nothing", "--resume"])
    add("train resume empty folder", [*tr, "--out", "empty", "--resume"], lambda case: (case / "empty").mkdir())
    add("train resume and overwrite", [*tr, "--out", "run", "--resume", "--overwrite"], _finished_run)
    add("train record exists", [*tr, "--out", "new", "--record", "old.rrd"], _existing("old.rrd"))
    add("train out held by another training", [*tr, "--out", "run"], _hold_lock("run"))

    # ---- evaluate
    for f in ("nope.parquet", "motion_dir", "a_file", "joint_str.parquet", "joint_list.parquet", "joint_bool.parquet",
              "time_str.parquet", "dur_text.parquet", "dur_nan.parquet", "dur_tiny.parquet", "dur_neg.parquet",
              "dur_huge.parquet", "dur_inf.parquet", "meta_binary.parquet", "A_edited_nan.parquet",
              "angles_huge.parquet", "missing_joint.parquet", "one_frame.parquet", "no_rows.parquet",
              "truncated.parquet", "random.parquet", "empty.parquet", "par1_only.parquet", "dm_digits.json",
              "dm_nested.json", "dm_nested_frames.json", "dm_not_json.json", "dm_binary.json", "dm_no_frames.json",
              "dm_list.json", "dm_short_frame.json", "dm_str.json", "dm_null.json", "dm_one_frame.json",
              "dm_neg_dur.json", "dm_tiny_dur.json", "dm_nan.json", "dm_inf_angle.json", "dm_big_angle.json",
              "dm_frames_dict.json", "dm_loop_obj.json", "time_nan.parquet", "time_decreasing.parquet",
              "time_zero.parquet", "time_uneven.parquet", "fps_text.parquet", "fps_contradicts.parquet",
              "loop_sideways.parquet", "format_99.parquet", "parquet_as.txt", "parquet_as.json", "fifo.parquet",
              "loop.parquet", "dangling.parquet", "dm_loop_sideways.json", "dm_uneven.json"):
        add(f"evaluate motion {f}", ["evaluate", f"{i}/{f}", "--steps", "20"])
    add("evaluate tiny duration --json", ["evaluate", m, "--steps", "20", "--json"])
    add("evaluate tiny duration --record", ["evaluate", m, "--steps", "20", "--record", "rec/x.rrd"])
    eval_args = {
        "steps 0": ["--steps", "0"], "steps -1": ["--steps", "-1"], "steps 1e9": ["--steps", "1000000000"],
        "steps text": ["--steps", "x"], "kp -1": ["--kp", "-1"], "kp 1e308": ["--kp", "1e308"], "kp nan": ["--kp", "nan"],
        "kd inf": ["--kd", "inf"], "kd text": ["--kd", "soft"], "controller bogus": ["--controller", "magic"],
        "record bad suffix": ["--record", "x.txt"], "record is a folder": ["--record", f"{i}/motion_dir"],
        "record under a file": ["--record", f"{i}/a_file/x.rrd"],
        "policy and controller": ["--policy", f"{i}/policy_random.zip", "--controller", "lookahead"],
    }
    for name, extra in eval_args.items():
        add(f"evaluate {name}", ["evaluate", a, *extra])
    for f in ("nope.zip", "motion_dir", "policy_random.zip", "policy_empty.zip", "policy_bad_data.zip",
              "policy_bad_meta.zip", "policy_garbage_pth.zip", "policy_truncated.zip", "a_file"):
        add(f"evaluate policy {f}", ["evaluate", a, "--steps", "20", "--policy", f"{i}/{f}"])
    add("evaluate record /proc/x.rrd", ["evaluate", a, "--steps", "20", "--record", "/proc/x.rrd"])
    add("evaluate record exists", ["evaluate", a, "--steps", "20", "--record", "old.rrd"], _existing("old.rrd"))
    add("evaluate record is a FIFO", ["evaluate", a, "--steps", "20", "--record", "f.rrd"],
        lambda case: os.mkfifo(case / "f.rrd"))
    add("evaluate bad motion, record newdir", ["evaluate", f"{i}/joint_str.parquet", "--record", "newdir/x.rrd"])

    # ---- extract
    ex = {"missing input": [f"{i}/nope.mp4"], "empty folder": [f"{i}/motion_dir"], "text as video": [f"{i}/a_file"],
          "random as jpg": [f"{i}/random.parquet"]}
    for name, src in ex.items():
        add(f"extract {name}", ["extract", *src, "--out", "m.parquet", "--quiet"])
    shipped_img = f"{i}/img.jpg"
    ex_args = {
        "out not parquet": ["--out", "m.txt"], "out under a file": ["--out", f"{i}/a_file/m.parquet"],
        "fps 0": ["--fps", "0"], "fps nan": ["--fps", "nan"], "fps -1": ["--fps", "-1"],
        "min-detection-rate 2": ["--min-detection-rate", "2"], "max-gap -1": ["--max-gap", "-1"],
        "min-cutoff 0": ["--min-cutoff", "0"], "beta -1": ["--beta", "-1"], "hold -1": ["--hold", "-1"],
        "transition nan": ["--transition", "nan"], "record txt": ["--record", "x.txt"],
        "max-hands 3": ["--max-hands", "3"], "hand bogus": ["--hand", "middle"],
        "reader bogus": ["--reader", "robot"],
        "out /proc/m.parquet": ["--out", "/proc/m.parquet"], "out exists": ["--out", "old.parquet"],
        "record exists": ["--record", "old.rrd"], "record /proc/x.rrd": ["--record", "/proc/x.rrd"],
    }
    for name, extra in ex_args.items():
        add(f"extract {name}", ["extract", shipped_img, "--out", "m.parquet", "--quiet", *extra],
            _existing("old.parquet", "old.rrd"))

    # ---- capture
    cap = {"seconds 0": ["--seconds", "0"], "seconds -1": ["--seconds", "-1"], "seconds nan": ["--seconds", "nan"],
           "seconds 1e9": ["--seconds", "1e9"], "fps -1": ["--fps", "-1"], "width -1": ["--width", "-1"],
           "out bad suffix": ["--out", "clip.txt"], "out under a file": ["--out", f"{i}/a_file/c.mp4"],
           "camera 99": ["--camera", "99"], "camera missing file": ["--camera", f"{i}/nope.mp4"],
           "camera text file": ["--camera", f"{i}/a_file"], "no out": [], "out exists": ["--out", "old.mp4"],
           "out /proc": ["--out", "/proc/c.mp4"]}
    for name, extra in cap.items():
        args = ["capture", "--quiet", "--seconds", "1", *extra]
        if name != "no out" and "--out" not in extra:
            args += ["--out", "clip.mp4"]
        add(f"capture {name}", args, _existing("old.mp4"))

    # ---- report
    add("report missing folder", ["report", "nope"])
    add("report a file", ["report", f"{i}/a_file"])
    add("report empty folder", ["report", f"{i}/motion_dir"])
    add("report motion as trials", ["report", "out/pd-x"], _sweep_folder(_overwrite("trials.parquet", SHIPPED_A.read_bytes())))
    add("report truncated trials", ["report", "out/pd-x"],
        _sweep_folder(_overwrite("trials.parquet", lambda f: (f / "trials.parquet").read_bytes()[:300])))
    add("report random trials", ["report", "out/pd-x"], _sweep_folder(_overwrite("trials.parquet", os.urandom(2000))))
    add("report wrong curves", ["report", "out/pd-x"], _sweep_folder(_overwrite("curves.parquet", SHIPPED_A.read_bytes())))
    add("report binary spec.yaml", ["report", "out/pd-x"], _sweep_folder(_overwrite("spec.yaml", os.urandom(300))))
    add("report list spec.yaml", ["report", "out/pd-x"], _sweep_folder(_overwrite("spec.yaml", b"- 1\n")))
    add("report folder without spec.yaml", ["report", "out/pd-x"], _sweep_folder(lambda f: (f / "spec.yaml").unlink()))

    # ---- query
    add("query missing folder", ["query", "nope", "SELECT 1"])
    add("query a file", ["query", f"{i}/a_file", "SELECT 1"])
    add("query empty folder", ["query", f"{i}/motion_dir", "SELECT 1"])
    for name, sql in {"syntax": "SELEC * FROM trials", "COPY TO": "COPY trials TO 'x.csv'",
                      "COPY TO parquet": "COPY (SELECT 1) TO 'y.parquet' (FORMAT parquet)",
                      "ATTACH": "ATTACH 'z.db' AS z", "read_csv": "SELECT * FROM read_csv('/etc/passwd')",
                      "INSTALL": "INSTALL httpfs", "LOAD": "LOAD httpfs", "SET": "SET enable_external_access=true",
                      "file table": "SELECT * FROM 'out/pd-x/trials.parquet'", "EXPORT": "EXPORT DATABASE 'dump'",
                      "unknown table": "SELECT * FROM motions", "empty": "   ", "unknown column": "SELECT zeta FROM trials",
                      "write_text": "SELECT * FROM glob('/*')", "CREATE TABLE": "CREATE TABLE z (a INT)",
                      "DELETE": "DELETE FROM trials", "INSERT": "INSERT INTO trials SELECT * FROM trials",
                      "UPDATE": "UPDATE trials SET objective = 0", "DROP": "DROP TABLE trials",
                      "two statements": "SELECT 1; DELETE FROM trials",
                      "WITH INSERT": "WITH t AS (SELECT * FROM trials) INSERT INTO trials SELECT * FROM t",
                      "PRAGMA": "PRAGMA database_list"}.items():
        add(f"query {name}", ["query", "out/pd-x", sql], _sweep_folder(None))
    add("query motion as trials", ["query", "out/pd-x", "SELECT count(*) FROM trials"],
        _sweep_folder(_overwrite("trials.parquet", SHIPPED_A.read_bytes())))
    add("query truncated trials", ["query", "out/pd-x", "SELECT count(*) FROM trials"],
        _sweep_folder(_overwrite("trials.parquet", lambda f: (f / "trials.parquet").read_bytes()[:300])))

    # ---- spell
    for name, text in {"no handshape héllo": "héllo", "empty": "", "only spaces": "   ", "punctuation": "HELLO?",
                       "newline": "A\nB", "tab": "A\tB", "huge": "A" * 100_000, "emoji": "HI \U0001f44b"}.items():
        add(f"spell text {name}", ["spell", text, "--out", "w.parquet", "--record", "w.rrd"])
    spell_args = {
        "rate 0": ["--rate", "0"], "rate -1": ["--rate", "-1"], "rate nan": ["--rate", "nan"],
        "rate inf": ["--rate", "inf"], "rate 1e9": ["--rate", "1e9"], "rate text": ["--rate", "fast"],
        "hold-fraction 1": ["--hold-fraction", "1"], "hold-fraction nan": ["--hold-fraction", "nan"],
        "hold-fraction -0.5": ["--hold-fraction", "-0.5"], "controller bogus": ["--controller", "magic"],
        "policy and controller": ["--policy", f"{i}/policy_random.zip", "--controller", "lookahead"],
        "out under a file": ["--out", f"{i}/a_file/w.parquet"], "out is a folder": ["--out", f"{i}/motion_dir"],
        "out in a missing folder under a file": ["--out", f"{i}/a_file/nowhere/w.parquet"],
        "record bad suffix": ["--record", "w.txt"], "record under a file": ["--record", f"{i}/a_file/w.rrd"],
        "record is a folder": ["--record", f"{i}/motion_dir"], "unknown option": ["--colour", "red"],
        "out /proc/x.parquet": ["--out", "/proc/x.parquet"], "out x.txt": ["--out", "x.txt"],
        "out exists": ["--out", "old.parquet"], "record exists": ["--record", "old.rrd"],
        "out is a FIFO": ["--out", f"{i}/fifo.parquet"], "record /proc/x.rrd": ["--record", "/proc/x.rrd"],
    }
    for name, extra in spell_args.items():
        add(f"spell {name}", ["spell", "AB", *extra], _existing("old.parquet", "old.rrd"))
    for f in ("nope.zip", "motion_dir", "a_file", "policy_random.zip", "policy_empty.zip", "policy_bad_data.zip",
              "policy_bad_meta.zip", "policy_garbage_pth.zip", "policy_truncated.zip", "joint_str.parquet"):
        add(f"spell policy {f}", ["spell", "AB", "--policy", f"{i}/{f}", "--out", "w.parquet"])
    add("spell no text", ["spell"])

    # ---- read
    for f in ("nope.parquet", "motion_dir", "a_file", "img.jpg", "policy_random.zip", "random.parquet", "empty.parquet",
              "truncated.parquet", "par1_only.parquet", "A_edited_nan.parquet", "angles_huge.parquet",
              "joint_str.parquet", "joint_list.parquet", "joint_bool.parquet", "time_str.parquet",
              "missing_joint.parquet", "one_frame.parquet", "no_rows.parquet", "dur_text.parquet", "dur_nan.parquet",
              "dur_tiny.parquet", "dur_huge.parquet", "meta_binary.parquet", "dm_digits.json", "dm_nested.json",
              "dm_nested_frames.json", "dm_not_json.json", "dm_binary.json", "dm_str.json", "dm_null.json",
              "dm_nan.json", "dm_inf_angle.json", "dm_tiny_dur.json", "dm_bool.json", "dm_big_int.json",
              "time_zero.parquet", "fps_contradicts.parquet", "format_99.parquet", "parquet_as.json", "fifo.parquet",
              "loop.parquet"):
        add(f"read motion {f}", ["read", f"{i}/{f}"])
    add("read library bogus", ["read", a, "--library", "greek"])
    add("read distance bogus", ["read", a, "--distance", "miles"])
    add("read reader bogus", ["read", a, "--reader", "robot"])
    add("read unknown option", ["read", a, "--colour", "red"])
    add("read no motion", ["read"])
    add("read two motions", ["read", a, a])

    # ---- view
    add("view missing", ["view", "nope.rrd"])
    add("view not rrd", ["view", f"{i}/a_file"])
    add("view empty folder", ["view", f"{i}/motion_dir"])
    for f in ("text.rrd", "empty.rrd", "random.rrd", "magic_only.rrd", "folder.rrd"):
        add(f"view {f}", ["view", f"{i}/{f}", "--print-command"])
    add("view folder of a text .rrd", ["view", f"{i}/fake_recordings", "--print-command"])
    add("view motion as .rrd", ["view", "A.rrd", "--print-command"], lambda case: shutil.copy(SHIPPED_A, case / "A.rrd"))
    add("view sweep without recordings", ["view", "out/pd-x", "--print-command"], _sweep_folder(None))
    add("view no path", ["view"])

    # ---- the CLI itself
    add("cli no command", [])
    add("cli unknown command", ["fly"])
    add("cli unknown option", ["report", "x", "--colour"])
    return c


# ---- running -----------------------------------------------------------------------------------
def _snapshot(*roots: Path) -> dict[str, tuple[int, int]]:
    out = {}
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            for name in dirnames + filenames:
                p = Path(dirpath) / name
                try:
                    st = p.lstat()
                except OSError:
                    continue
                out[str(p)] = (st.st_size, st.st_mtime_ns) if p.is_file() else (-1, 0)
    return out


def run_case(case: Case, root: Path, env: dict[str, str], timeout_s: float = CASE_TIMEOUT_S) -> Outcome:
    folder = Path(tempfile.mkdtemp(prefix="case-", dir=root))
    if case.setup is not None:
        case.setup(folder)
    args = [a.replace("{in}", str(INPUTS)).replace("{case}", str(folder)).replace("{fake}", str(FAKE_PORT))
            for a in case.args]
    before = _snapshot(folder, INPUTS)
    t0 = time.monotonic()
    try:
        proc = subprocess.run([sys.executable, "-m", "orchestrator.cli", *args], cwd=folder, env=env,
                              capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL)
        rc, err = proc.returncode, proc.stderr
    except subprocess.TimeoutExpired as exc:
        rc, err = None, (exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) else (exc.stderr or "")
    seconds = time.monotonic() - t0
    after = _snapshot(folder, INPUTS)
    holder = HOLDERS.pop(folder, None)
    if holder is not None:
        holder.kill()
        holder.wait()
    changed = sorted(set(before) ^ set(after) | {p for p in before if p in after and before[p] != after[p]})
    changed = [os.path.relpath(p, folder) for p in changed]
    shutil.rmtree(folder, ignore_errors=True)
    return Outcome(case, rc, err, seconds, changed)


def make_sweep_template(root: Path, env: dict[str, str]) -> Path:
    """One real finished sweep (pd-x, 2 trials), copied and damaged by the resume/report/query cases."""
    out = root / "template"
    proc = subprocess.run([sys.executable, "-m", "orchestrator.cli", "sweep", str(INPUTS / "good.yaml"), "--out-root",
                           str(out), "--quiet", "--recordings", "none"], env=env, capture_output=True, text=True,
                          timeout=600)
    if proc.returncode != 0:
        raise SystemExit(f"could not make the template sweep: {proc.stderr}")
    return out / "pd-x"


def make_train_template(root: Path, env: dict[str, str]) -> Path:
    """One real finished training (one rollout), copied by the overwrite and resume cases."""
    out = root / "train-template"
    proc = subprocess.run([sys.executable, "-m", "orchestrator.cli", "train", str(SHIPPED_A), *TINY_TRAIN,
                           "--out", str(out)], env=env, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise SystemExit(f"could not make the template training: {proc.stderr}")
    return out


def main(argv: list[str] | None = None) -> int:
    global INPUTS, SWEEP_TEMPLATE, TRAIN_TEMPLATE, FAKE_PORT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-k", default="", help="only cases whose name contains this")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", type=Path, default=None, help="also write every outcome as JSON")
    ap.add_argument("--timeout", type=float, default=CASE_TIMEOUT_S, help="seconds before a case counts as hung")
    ap.add_argument("--progress", action="store_true", help="print each case's outcome as it ends")
    args = ap.parse_args(argv)
    env = {**os.environ, "PYTHONPATH": f"{REPO}{os.pathsep}{os.environ.get('PYTHONPATH', '')}".rstrip(os.pathsep)}
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    root = Path(tempfile.mkdtemp(prefix="sila-bad-inputs-"))
    try:
        INPUTS = root / "inputs"
        make_inputs(INPUTS)
        import cv2

        cv2.imwrite(str(INPUTS / "img.jpg"), np.full((64, 64, 3), 255, np.uint8))  # a real image with no hand
        FAKE_PORT = _silent_server()
        todo = [c for c in cases() if args.k in c.name]
        SWEEP_TEMPLATE = make_sweep_template(root, env)
        if any(c.setup is _finished_run for c in todo):
            TRAIN_TEMPLATE = make_train_template(root, env)
        t0 = time.monotonic()
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            def one(c: Case) -> Outcome:
                o = run_case(c, root, env, args.timeout)
                if args.progress:
                    print(f"{'clean' if o.clean else 'NOT CLEAN'}  {o.seconds:5.1f} s  {c.name}", flush=True)
                return o

            outcomes = list(pool.map(one, todo))
        wall = time.monotonic() - t0
    finally:
        shutil.rmtree(root, ignore_errors=True)
    report(outcomes, wall)
    if args.json:
        args.json.write_text(json.dumps([{"case": o.case.name, "args": o.case.args, "rc": o.rc, "stderr": o.stderr,
                                          "seconds": round(o.seconds, 2), "changed": o.changed, "clean": o.clean}
                                         for o in outcomes], indent=1))
    return 0 if all(o.clean for o in outcomes) else 1


COMMANDS = ("sweep", "train", "evaluate", "spell", "read", "extract", "capture", "report", "query", "view")


def _command(o: Outcome) -> str:
    return o.case.args[0] if o.case.args and o.case.args[0] in COMMANDS else "(cli)"


def report(outcomes: list[Outcome], wall: float) -> None:
    commands = [c for c in (*COMMANDS, "(cli)") if any(_command(o) == c for o in outcomes)]
    header = f"{'command':<10}{'tried':>6}{'clean':>6}{'traceback':>10}{'wrong exit':>11}{'not 1 line':>11}{'wrote':>6}"
    print(header)
    print("-" * len(header))
    rows = [(cmd, [o for o in outcomes if _command(o) == cmd]) for cmd in commands]
    rows.append(("total", outcomes))
    for cmd, group in rows:
        print(f"{cmd:<10}{len(group):>6}{sum(o.clean for o in group):>6}{sum(o.traceback for o in group):>10}"
              f"{sum(o.rc != 2 for o in group):>11}{sum(not o.one_line for o in group):>11}"
              f"{sum(bool(o.changed) for o in group):>6}")
    slowest = max(outcomes, key=lambda o: o.seconds)
    print(f"\n{len(outcomes)} cases in {wall:.0f} s; slowest {slowest.case.name!r} {slowest.seconds:.1f} s")
    for o in outcomes:
        if not o.clean:
            last = o.stderr.strip().splitlines()[-1] if o.stderr.strip() else "(no stderr)"
            print(f"NOT CLEAN  {o.case.name}: rc={o.rc} lines={len(o.stderr.strip().splitlines())} "
                  f"wrote={o.changed[:3]} :: {last[:200]}")


if __name__ == "__main__":
    sys.exit(main())
