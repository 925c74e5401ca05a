"""`sila-orchestrate report artifacts/<sweep>`: Markdown and PNG figures next to the tables."""

from __future__ import annotations

import argparse
from pathlib import Path

from orchestrator.report import write_report

NAME = "report"
HELP = "Write report.md and PNG figures for a sweep folder (PD gains and PCCs, best/worst trials, Table II)."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("folder", type=Path, help="the sweep's artifacts folder, e.g. artifacts/pd-quick")


def run(args: argparse.Namespace) -> int:
    out = write_report(args.folder)
    print(out)
    return 0
