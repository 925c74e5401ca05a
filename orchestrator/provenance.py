"""The sweep folder's identity files: spec.yaml (resolved) and provenance.json (commit, seeds, runs).

A folder belongs to one spec. Running a different spec under the same name is refused instead of
silently mixing two sweeps' rows in one table.
"""

from __future__ import annotations

import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

from orchestrator.results import utc_now
from orchestrator.spec import SweepSpec, dump_spec
from sila_core.errors import ConfigError

SPEC_FILE = "spec.yaml"
PROVENANCE_FILE = "provenance.json"
REPO_ROOT = Path(__file__).resolve().parents[1]


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def git_commit() -> str | None:
    return _git("rev-parse", "HEAD") or None


def git_dirty() -> bool | None:
    status = _git("status", "--porcelain", "--untracked-files=no")
    return None if status is None else bool(status)


def spec_seeds(spec: SweepSpec) -> dict[str, Any]:
    seeds: dict[str, Any] = {"sampler": spec.seed}
    if spec.pd_tuning is not None:
        seeds["sampler_per_sub_sweep"] = [spec.seed + i for i in range(len(spec.pd_tuning.bounds))]
        seeds["motion"] = spec.pd_tuning.motion_seed
    if spec.hyperparameter is not None:
        seeds["training"] = list(spec.hyperparameter.seeds)
    if spec.grid is not None:
        seeds["training"] = list(spec.grid.seeds)
    return seeds


def _write_text_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def _first_difference(a: Any, b: Any, path: str = "") -> str:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return _first_difference(a.get(k), b.get(k), f"{path}.{k}" if path else k)
    return path or "spec"


def prepare_folder(spec: SweepSpec, folder: Path, run_info: dict[str, Any]) -> bool:
    """Create or re-open the sweep folder. Returns True when resuming an existing sweep."""
    folder.mkdir(parents=True, exist_ok=True)
    spec_path = folder / SPEC_FILE
    resolved = spec.to_dict()
    resuming = spec_path.exists()
    if resuming:
        stored = yaml.safe_load(spec_path.read_text())
        if stored != resolved:
            key = _first_difference(stored, resolved)
            raise ConfigError(
                f"{folder} holds sweep {spec.name!r} with a different spec ({key} differs), expected the same spec "
                "to resume; rename the sweep or remove the folder"
            )
    else:
        _write_text_atomic(spec_path, dump_spec(spec))
    prov_path = folder / PROVENANCE_FILE
    prov: dict[str, Any] = json.loads(prov_path.read_text()) if prov_path.exists() else {
        "sweep": spec.name,
        "kind": spec.kind,
        "created_at": utc_now().isoformat(),
        "git_commit": git_commit(),
        "git_dirty": git_dirty(),
        "seeds": spec_seeds(spec),
        "runs": [],
    }
    prov["runs"].append(
        {
            "started_at": utc_now().isoformat(),
            "git_commit": git_commit(),
            "host": socket.gethostname(),
            "python": platform.python_version(),
            "argv": sys.argv,
            **run_info,
        }
    )
    _write_text_atomic(prov_path, json.dumps(prov, indent=2, default=str))
    return resuming
