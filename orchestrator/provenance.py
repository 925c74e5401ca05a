"""The sweep folder's identity files: spec.yaml (resolved), train_configs.json (what its presets
resolved to) and provenance.json (commit, seeds, runs).

A folder belongs to one spec. Running a different spec under the same name is refused instead of
silently mixing two sweeps' rows in one table, and so is the same spec once a preset it names has
changed its values.
"""

from __future__ import annotations

import json
import platform
import socket
import sys
from pathlib import Path
from typing import Any

import yaml

from orchestrator.results import utc_now
from orchestrator.spec import SweepSpec, dump_spec
from sila_core.errors import ConfigError
from sila_core.util.io import git_commit, git_dirty, write_text
from sila_core.util.lock import LOCK_FILE

SPEC_FILE = "spec.yaml"
PROVENANCE_FILE = "provenance.json"
TRAIN_CONFIGS_FILE = "train_configs.json"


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


def _first_difference(a: Any, b: Any, path: str = "") -> str:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return _first_difference(a.get(k), b.get(k), f"{path}.{k}" if path else k)
    return path or "spec"


def _is_relative_path(ref: Any) -> bool:
    return isinstance(ref, str) and ref != "shipped" and not ref.startswith(("shipped:", "random:")) \
        and not Path(ref).is_absolute()


def spec_identity(resolved: dict[str, Any]) -> dict[str, Any]:
    """What makes two specs the same sweep: everything but the spec file's folder, except that a
    relative motion path counts as the file it names (the same spec copied elsewhere is the same
    sweep; one whose relative motion now names another file is not)."""
    out = {k: v for k, v in resolved.items() if k != "base_dir"}
    out.setdefault("hand_model", "paper15")  # a spec written before hands had names is paper15's
    base = Path(str(resolved.get("base_dir") or "."))
    for section, key in (("hyperparameter", "motion"), ("grid", "motions")):
        sec = out.get(section)
        if isinstance(sec, dict) and _is_relative_path(sec.get(key)):
            out[section] = {**sec, key: str((base / sec[key]).resolve())}
    return out


def check_folder(spec: SweepSpec, folder: Path) -> bool:
    """Read-only: True when `folder` holds this spec's sweep (resume), False when it is new.

    Raises ConfigError when it holds another spec, or is not a sweep folder at all."""
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{folder}: is a file, expected a sweep folder (or nothing) there")
    spec_path = folder / SPEC_FILE
    if not spec_path.exists():
        if folder.exists() and any(p.name != LOCK_FILE for p in folder.iterdir()):  # its own lock aside
            raise ConfigError(f"{folder}: exists without {SPEC_FILE}, expected a sweep folder or no folder; "
                              "rename the sweep or remove the folder")
        return False
    try:
        stored = yaml.safe_load(spec_path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        raise ConfigError(f"{spec_path}: not a readable spec, expected the spec.yaml this sweep wrote") from None
    if not isinstance(stored, dict) or spec_identity(stored) != spec_identity(spec.to_dict()):
        key = _first_difference(spec_identity(stored) if isinstance(stored, dict) else {},
                                spec_identity(spec.to_dict()))
        raise ConfigError(
            f"{folder} holds sweep {spec.name!r} with a different spec ({key} differs), expected the same spec "
            "to resume; rename the sweep or remove the folder"
        )
    prov_path = folder / PROVENANCE_FILE
    if prov_path.exists():
        try:
            prov = json.loads(prov_path.read_text())
            ok = isinstance(prov, dict) and isinstance(prov.get("runs"), list)
        except (OSError, UnicodeDecodeError, ValueError):
            ok = False
        if not ok:
            raise ConfigError(f"{prov_path}: not readable, expected the provenance.json this sweep wrote")
    return True


def _stored_train_configs(folder: Path) -> dict[str, dict[str, Any]] | None:
    """What this folder's trials trained with: train_configs.json, or for a folder written before
    that file existed, the config.json of each grid trial's model (None when neither is there)."""
    path = folder / TRAIN_CONFIGS_FILE
    if path.exists():
        try:
            stored = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, ValueError):
            stored = None
        if not isinstance(stored, dict) or not all(isinstance(v, dict) for v in stored.values()):
            raise ConfigError(f"{path}: not readable, expected the {TRAIN_CONFIGS_FILE} this sweep wrote")
        return stored
    found: dict[str, dict[str, Any]] = {}
    for cfg_path in sorted((folder / "models").glob("*/config.json")):
        try:
            config = json.loads(cfg_path.read_text())
        except (OSError, UnicodeDecodeError, ValueError):
            continue  # a run that did not get as far as a whole config.json tells nothing
        if isinstance(config, dict) and isinstance(config.get("algo"), str):
            config.pop("seed", None)
            found.setdefault(f"grid.train.{config['algo']}", config)
    return found or None


def check_train_configs(folder: Path, configs: dict[str, dict[str, Any]]) -> None:
    """Refuse to resume when a preset now resolves to other values than the folder's trials ran with.

    Only the keys the folder recorded are compared, at every depth: a field added since keeps, by
    its default, the behaviour the trials had."""
    stored = _stored_train_configs(folder)
    for where, old in (stored or {}).items():
        if where not in configs:
            continue
        new = _restricted(configs[where], old)
        if new != old:
            key = _first_difference(old, new)
            old_v, new_v = _lookup(old, key), _lookup(new, key)
            raise ConfigError(
                f"{folder}: {where} (preset {new.get('preset')!r}) now resolves to {key}={new_v!r}, but this "
                f"sweep's trials ran with {key}={old_v!r}; expected the same training config to resume; "
                "rename the sweep or remove the folder"
            )


def _restricted(new: dict[str, Any], old: dict[str, Any]) -> dict[str, Any]:
    """`new` with only the keys `old` has, at every depth."""
    return {k: _restricted(new[k], v) if isinstance(v, dict) and isinstance(new.get(k), dict) else new.get(k)
            for k, v in old.items()}


def _lookup(d: dict[str, Any], dotted: str) -> Any:
    for part in dotted.split("."):
        if not isinstance(d, dict):
            return None
        d = d.get(part)  # type: ignore[assignment]
    return d


def prepare_folder(spec: SweepSpec, folder: Path, run_info: dict[str, Any], resuming: bool | None = None,
                   configs: dict[str, dict[str, Any]] | None = None) -> bool:
    """Create or re-open the sweep folder and log this run. Returns True when resuming.

    Call it once every check has passed (`resuming`: what check_folder said then)."""
    if resuming is None:
        resuming = check_folder(spec, folder)
    folder.mkdir(parents=True, exist_ok=True)
    if not resuming:
        write_text(folder / SPEC_FILE, dump_spec(spec))
    if configs and not (folder / TRAIN_CONFIGS_FILE).exists():
        write_text(folder / TRAIN_CONFIGS_FILE, json.dumps(configs, indent=2, sort_keys=True))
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
    write_text(prov_path, json.dumps(prov, indent=2, default=str))
    return resuming
