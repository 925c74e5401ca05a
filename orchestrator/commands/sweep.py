"""`sila-orchestrate sweep SPEC`: run a sweep spec on Ray (embedded locally, or `--address` a cluster)."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path
from typing import Any

from orchestrator.spec import load_spec
from orchestrator.sweep import SweepInterrupted, SweepOptions, run_sweep

NAME = "sweep"
HELP = "Run a sweep spec (pd_tuning, hyperparameter or grid) on Ray; resumable: rerun the same command."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", help="YAML sweep spec, e.g. sweeps/pd-quick.yaml")
    p.add_argument("--address", default=None, help="Ray cluster to join: auto or ray://HOST:10001 (default: embedded local Ray)")
    p.add_argument("--out-root", type=Path, default=Path("artifacts"), help="parent of the sweep folder (default artifacts)")
    p.add_argument("--recordings", choices=("none", "best", "all"), default=None,
                   help="Rerun recordings to save: none, best (default; per sub-sweep) or all")
    p.add_argument("--max-concurrent", type=int, default=None, help="trials in flight (default: the spec's, else cluster CPUs)")
    p.add_argument("--quiet", action="store_true", help="no live progress display; print only the summary (CI)")


def _sigterm_as_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt  # a job scheduler's SIGTERM stops the sweep as cleanly as Ctrl-C


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    if args.max_concurrent is not None and args.max_concurrent < 1:
        print(f"sila-orchestrate sweep: error: --max-concurrent {args.max_concurrent}, expected >= 1", file=sys.stderr)
        return 2
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _sigterm_as_interrupt)
    opts = SweepOptions(args.out_root, args.address, args.recordings, args.quiet, args.max_concurrent)
    try:
        summary = run_sweep(spec, opts)
    except SweepInterrupted as exc:
        print(f"sila-orchestrate sweep: {exc}", file=sys.stderr)
        return 130
    for w in summary.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(summary.line())
    return 0
