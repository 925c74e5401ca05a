"""Trials never touch the driver's files: their models and recordings come back with their outcome.

The last test runs a sweep on a two-raylet loopback cluster: the head (where the driver connects)
has no CPUs, so every trial runs on the other raylet, started in another working directory.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml
from sweep_helpers import spec_of

from orchestrator.trials import Artifact, TrialContext, TrialRequest, run_trial, write_artifacts
from sila_core.errors import ConfigError
from sila_core.learning import load_policy
from sila_core.motion import load_motion, shipped_motion_path

RAY = Path(sys.executable).parent / "ray"


def _grid(name: str, motions: str = "shipped", recordings: str = "all") -> dict:
    return {
        "name": name, "kind": "grid", "seed": 0, "recordings": recordings,
        "execution": {"num_cpus_per_trial": 1, "max_concurrent": 1},
        "grid": {"letters": ["A"], "motions": motions, "seeds": [0], "algos": ["ppo"], "retargeting": True,
                 "eval_steps": 40,
                 "train": {"ppo": {"preset": "fast", "total_steps": 128, "eval_every": 64, "n_envs": 1,
                                   "hidden_sizes": [16], "algo_params": {"n_steps": 64, "batch_size": 32, "n_epochs": 1}}}},
    }


def test_a_trial_returns_its_files_and_leaves_none_behind(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cwd, temp = tmp_path / "cwd", tmp_path / "temp"
    cwd.mkdir()
    temp.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    spec = spec_of(_grid("artifacts"))
    request = TrialRequest("grid", "g-0001", 0, {"letter": "A", "algo": "ppo", "seed": 0})
    out = run_trial(spec, request, TrialContext("all", "grid"))
    # Nothing written where the worker runs, and its temporary folder is gone.
    assert list(cwd.iterdir()) == [] and [p.name for p in temp.iterdir() if p.name.startswith("sila-")] == []
    paths = {a.path for a in out.artifacts}
    assert out.values["model_path"] in paths and out.values["recording_path"] == "recordings/g-0001.rrd" in paths
    folder = tmp_path / "sweep"
    write_artifacts(folder, out.artifacts, out.values)
    assert Path(out.values["model_path"]).is_file() and Path(out.values["model_path"]).parent.parent == folder / "models"
    load_policy(out.values["model_path"])
    assert Path(out.values["recording_path"]) == folder / "recordings" / "g-0001.rrd"


def test_damaged_or_escaping_artifacts_are_refused(tmp_path: Path) -> None:
    good = Artifact("models/x/model.zip", b"abc", "0" * 64)
    with pytest.raises(ConfigError, match="damaged in transfer"):
        write_artifacts(tmp_path, (good,), {})
    escaping = Artifact("../outside.zip", b"abc", Artifact.of("x", _file(tmp_path / "src", b"abc")).sha256)
    with pytest.raises(ConfigError, match="outside the sweep folder"):
        write_artifacts(tmp_path / "sweep", (escaping,), {})
    assert not (tmp_path / "outside.zip").exists() and not (tmp_path / "models").exists()


def _file(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray_start(args: list[str], cwd: Path, tmp: Path, log: Path) -> subprocess.Popen:
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "TMPDIR": str(tmp)}
    tmp.mkdir(parents=True)
    return subprocess.Popen([str(RAY), "start", "--block", "--disable-usage-stats", *args], cwd=cwd, env=env,
                            stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True)


def _stop_cluster(procs: list[subprocess.Popen], root: Path) -> None:
    """End the `ray start` processes and every Ray process they started. Those leave the process
    group, and `ray stop` would also end the test session's own embedded Ray: match them by the
    temporary folder in their command line instead."""
    for proc in procs:
        proc.terminate()
    mine = str(root).encode()
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if mine in cmdline.read_bytes() and int(cmdline.parent.name) != os.getpid():
                os.kill(int(cmdline.parent.name), signal.SIGKILL)
        except (OSError, ValueError):
            pass  # gone meanwhile, or not ours to read
    for proc in procs:
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:  # `ray start --block` waiting on children already killed
            proc.kill()
            proc.wait(timeout=30)


def _wait_for(address: str, text: str, timeout: float) -> None:
    """Until `ray status` at `address` answers with `text` in it."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        done = subprocess.run([str(RAY), "status", f"--address={address}"], capture_output=True, text=True)
        if done.returncode == 0 and text in done.stdout:
            return
        time.sleep(2)
    pytest.fail(f"the loopback cluster at {address} never showed {text!r}: {done.stdout[-400:]} {done.stderr[-400:]}")


@pytest.mark.slow
@pytest.mark.skipif(not RAY.is_file(), reason=f"needs Ray's `ray` command beside {sys.executable}")
def test_a_sweep_on_a_two_raylet_cluster_brings_every_file_to_the_driver(tmp_path: Path) -> None:
    driver, head_dir, worker_dir = tmp_path / "driver", tmp_path / "head", tmp_path / "worker"
    for d in (driver, head_dir, worker_dir):
        d.mkdir()
    motions = driver / "motions"
    motions.mkdir()
    shutil.copy(shipped_motion_path("A"), motions / "A.parquet")  # a motion only the driver's disk holds
    spec = driver / "cluster.yaml"
    spec.write_text(yaml.safe_dump(_grid("on-cluster", motions="motions")))
    port = _free_port()
    address = f"127.0.0.1:{port}"
    # Ray's own files (sockets: at most 107 bytes of path) go in a short folder of their own.
    ray_tmp = Path(tempfile.mkdtemp(prefix="sila-ray-", dir="/tmp"))
    head = _ray_start(["--head", f"--port={port}", "--num-cpus=0", "--include-dashboard=false",
                       "--node-ip-address=127.0.0.1"], head_dir, ray_tmp / "h", tmp_path / "head.log")
    procs = [head]
    try:
        # Hang guards, not timings: on a loaded 2-core host the head took more than 120 s to answer.
        _wait_for(address, "Node status", 300)  # the head's GCS answers: a worker can join
        procs.append(_ray_start([f"--address={address}", "--num-cpus=1", "--node-ip-address=127.0.0.1"], worker_dir,
                                ray_tmp / "w", tmp_path / "worker.log"))
        _wait_for(address, "/1.0 CPU", 300)
        done = subprocess.run([sys.executable, "-m", "orchestrator.cli", "sweep", str(spec), "--address", address,
                               "--out-root", "out", "--quiet"], cwd=driver, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
    finally:
        _stop_cluster(procs, ray_tmp)
        shutil.rmtree(ray_tmp, ignore_errors=True)
    folder = driver / "out" / "on-cluster"
    rows = pq.read_table(folder / "trials.parquet").to_pylist()
    assert sorted(r["algo"] for r in rows) == ["ppo", "retargeting"] and {r["status"] for r in rows} == {"complete"}
    for r in rows:
        assert Path(r["recording_path"]).parent == folder / "recordings" and Path(r["recording_path"]).is_file()
    ppo = next(r for r in rows if r["algo"] == "ppo")
    assert Path(ppo["model_path"]).is_relative_to(folder / "models")
    load_policy(ppo["model_path"])
    load_motion(motions / "A.parquet")
    assert list(worker_dir.iterdir()) == []  # the worker node wrote nothing in its working directory
