"""The benchmarks' training configs still build: a preset or range change breaks them here, not
an hour into a benchmark run."""

from __future__ import annotations

from pathlib import Path

import pytest

from sila_core.learning import TrainConfig

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(autouse=True)
def _benchmarks_on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))  # as when a script runs from its folder


def test_sac_speed_variants_build() -> None:
    import sac_speed

    configs = sac_speed.variants([2, 1])
    assert len(configs) == 4 and all(isinstance(c, TrainConfig) for c in configs.values())
    delays = [c.algo_params["actor_delay_updates"] for c in configs.values() if c.preset == "fast"]
    assert delays == [500, 125, 63]  # the actor starts after the same env steps


@pytest.mark.parametrize("name", ["ppo", "ppo-sync", "sac", "sac-sync", "sac-sb3", "sac-64x64", "ppo-tanh-64"])
def test_training_throughput_variants_build(name: str) -> None:
    import training_throughput

    assert isinstance(training_throughput.variant_config(name), TrainConfig)


def test_training_throughput_sac_baselines_are_one_process() -> None:
    """The SAC baselines the preset is divided by run SB3's order in one process."""
    import training_throughput

    for name in ("sac-sync", "sac-sb3", "sac-64x64"):
        config = training_throughput.variant_config(name)
        assert not config.overlap_updates and config.env_workers == 0, name
    assert training_throughput.variant_config("sac-64x64").per_joint_actor == (64, 64)
