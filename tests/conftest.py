"""Shared test fixtures. `../shared/data` holds real reference data (not in this repo)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("SILA_SHARED_DATA", REPO_ROOT.parent / "shared" / "data"))
LETTERS = ("A", "B", "C", "D", "E", "F")


@pytest.fixture(scope="session")
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.skip(f"reference data not found at {SHARED_DATA} (../shared/data beside the repo; CI has it)")
    return SHARED_DATA


@pytest.fixture(scope="session")
def authors_motion_dir(shared_data: Path) -> Path:
    d = shared_data / "deepmimic_motions"
    if not d.is_dir():
        pytest.skip(f"{d} not found: the authors' DeepMimic motions are needed")
    return d


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (`make test` runs two workers, `--dist loadgroup`), every test that uses
    the session's local Ray runs on one worker: one Ray start, not one per worker, and never two
    local Ray instances of 2 CPUs each on a 2-core machine. Without xdist the mark does nothing."""
    for item in items:
        if "ray_local" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("ray_local"))


@pytest.fixture(scope="session")
def ray_local():
    """Start local Ray once (2 CPUs); run_sweep reuses it and leaves it running.

    The first sweep test to run starts Ray; ray.shutdown at the end is idempotent."""
    import ray

    if not ray.is_initialized():
        ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()
