"""docs/results.md: each table names its command and a committed artifact, and the
deterministic ones regenerate to the artifact's numbers."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from sila_core.control.retargeting import ZeroActionController
from sila_core.env import EnvConfig
from sila_core.evaluation import evaluate, evaluate_retargeting
from sila_core.motion import load_motion, shipped_motion_path
from sila_core.sim import SimConfig

REPO = Path(__file__).resolve().parents[1]
DOC = (REPO / "docs" / "results.md").read_text()


def test_every_section_names_a_command_and_an_existing_artifact() -> None:
    sections = [s for s in re.split(r"^## ", DOC, flags=re.M)[1:] if "|---" in s]
    assert sections
    for section in sections:
        title = section.splitlines()[0]
        command = r"python benchmarks/\w+\.py|sila-orchestrate sweep sweeps/[\w.-]+\.yaml"
        assert re.search(command, section), f"{title}: no regenerating command"
        artifacts = re.findall(r"`(docs/results/[\w./-]+)`", section)
        assert artifacts, f"{title}: no committed artifact"
        for path in artifacts:
            assert (REPO / path).is_file(), f"{title}: {path} is missing"


@pytest.mark.parametrize("letter", ["A", "D"])
def test_the_controllers_table_regenerates(letter: str) -> None:
    with (REPO / "docs" / "results" / "controllers.csv").open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["motions"] == "sila" and r["letter"] == letter]
    row = next(r for r in rows if r["contact"] == "on")
    motion = load_motion(shipped_motion_path(letter))
    assert round(evaluate_retargeting(motion).total, 2) == float(row["retargeting"])
    zero_point = evaluate(ZeroActionController(), motion, 2000, EnvConfig.residual()).total
    assert round(zero_point, 2) == float(row["feedback_zero_point"])
    assert f"| sila | {letter} | on | {float(row['retargeting']):.2f} |" in DOC
    off = next(r for r in rows if r["contact"] == "off")
    free = EnvConfig(sim=SimConfig(self_collision=False))
    assert round(evaluate_retargeting(motion, env_config=free).total, 2) == float(off["retargeting"])
