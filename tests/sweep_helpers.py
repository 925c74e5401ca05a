"""Helpers for the sweep tests: one local Ray for the whole session, tiny specs in tmp folders."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from orchestrator.spec import SweepSpec, parse_spec

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def ray_local():
    """Start local Ray once (2 CPUs); run_sweep reuses it and leaves it running.

    Imported by several test modules: the first to run starts Ray; ray.shutdown at the end is idempotent."""
    import ray

    if not ray.is_initialized():
        ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()


def tiny_pd(name: str = "pd-test", **section: Any) -> dict[str, Any]:
    pd = {"bounds": [10, 1], "trials_per_bound": 3, "motion_seed": 0, "steps": 60}
    pd.update(section)
    return {"name": name, "kind": "pd_tuning", "seed": 0, "execution": {"num_cpus_per_trial": 1, "max_concurrent": 2},
            "recordings": "none", "pd_tuning": pd}


def tiny_hp(name: str = "hp-test", trials: int = 3, **extra: Any) -> dict[str, Any]:
    doc = {
        "name": name, "kind": "hyperparameter", "seed": 0,
        "execution": {"num_cpus_per_trial": 1, "max_concurrent": 2}, "recordings": "none",
        "hyperparameter": {
            "algo": "ppo", "motion": "random:3", "trials": trials, "seeds": [0],
            "train": {"preset": "fast", "total_steps": 128, "eval_every": 64, "n_envs": 1, "hidden_sizes": [16],
                      "algo_params": {"n_steps": 64, "batch_size": 32, "n_epochs": 1}, "overrides": {"eval_steps": 40}},
            "space": {"learning_rate": {"choices": [1.0e-5, 3.0e-4]}, "gamma": {"low": 0.9, "high": 0.99}},
            "pruner": {"kind": "median", "n_startup_trials": 1, "n_warmup_steps": 0},
        },
    }
    doc["hyperparameter"].update(extra)
    return doc


def spec_of(doc: dict[str, Any]) -> SweepSpec:
    return parse_spec(doc, REPO_ROOT)


def write_spec(tmp: Path, doc: dict[str, Any]) -> Path:
    path = tmp / f"{doc['name']}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path
