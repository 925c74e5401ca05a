"""The orchestrator's input boundary: every user-supplied file and number is checked before any
work starts, so that a bad one is a one-line SiLaError naming it and what was expected, never a
traceback.

- Motion files and policy zips: sila_core's readers (load_motion, load_policy) raise MotionError
  or PolicyError naming the file for anything a damaged or foreign file holds (a string joint
  column, a 5000-digit number, 200k nested brackets, a frame duration outside
  [MIN_FRAME_S, MAX_FRAME_S], a damaged sila_policy.json); here they are read once, up front.
- SB3 hyperparameters: sila_core.learning.sb3_ranges, checked by key before any folder is made,
  under the name the user wrote (`train.algo_params.gamma`, `--set gamma`).
- Numbers on the command line: finite and in range (argparse types).
- Scores: an evaluation whose total or a term is not finite is an error, never a result.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.safe_yaml import shown
from sila_core.errors import ConfigError, SiLaError
from sila_core.learning.sb3_ranges import SB3_RANGES, check_sb3_params, check_sb3_value
from sila_core.motion.reference import MAX_FRAME_S, MIN_FRAME_S, check_motion

if TYPE_CHECKING:
    from sila_core.evaluation import EvaluationResult

__all__ = [
    "GAIN_MAX", "MAX_FRAME_S", "MIN_FRAME_S", "SB3_RANGES", "SEED_MAX", "STEPS_MAX", "check_motion",
    "check_policy", "check_sb3_params", "check_sb3_value", "check_score", "load_motion_file", "number",
]

SEED_MAX = 2**32 - 1  # numpy's and SB3's seeds are 32-bit
GAIN_MAX = 1e4  # PD gains: the paper sweeps up to 100
STEPS_MAX = 10**9


# ---- motions -------------------------------------------------------------------------------------
def load_motion_file(path: str | Path) -> Any:
    """sila_core.motion.load_motion: a ReferenceMotion, or a MotionError naming `path`."""
    from sila_core.motion import load_motion

    motion = load_motion(path)
    check_motion(motion, str(path))
    return motion


# ---- scores --------------------------------------------------------------------------------------
def check_score(result: EvaluationResult, label: str) -> None:
    """A score that is not a finite number is a failed evaluation, never a result to print or record."""
    bad = {k: v for k, v in {"total": result.total, **result.term_sums}.items() if not math.isfinite(v)}
    if bad:
        raise SiLaError(f"{label}: the evaluation scored {', '.join(f'{k} {v}' for k, v in bad.items())}, "
                        "expected finite numbers (check the motion's frame duration and angles, and the gains)")


# ---- policies ------------------------------------------------------------------------------------
def check_policy(path: str | Path) -> None:
    """Load the policy once, so a damaged zip fails here with its path instead of mid-evaluation."""
    from sila_core.learning import load_policy

    load_policy(path)  # PolicyError naming `path` for a missing, damaged or foreign zip


# ---- command-line numbers ------------------------------------------------------------------------
def number(low: float | None = None, high: float | None = None, low_inclusive: bool = True,
           integer: bool = False) -> Callable[[str], float | int]:
    """An argparse `type`: a finite number (or integer) within [low, high]; else argparse's one-line error."""
    fmt = "d" if integer else "g"

    def parse(text: str) -> float | int:
        try:
            value: float | int = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{shown(text)}, expected {'an integer' if integer else 'a number'}") from None
        if not integer and not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{shown(text)}, expected a finite number")
        if low is not None and (value < low if low_inclusive else value <= low):
            raise argparse.ArgumentTypeError(f"{shown(value)}, expected a value {'>=' if low_inclusive else '>'} {low:{fmt}}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"{shown(value)}, expected a value <= {high:{fmt}}")
        return value

    parse.__name__ = "integer" if integer else "number"  # argparse names the type in its messages
    return parse


# ---- hand models ---------------------------------------------------------------------------------
def add_hand_model_argument(p: argparse.ArgumentParser, default_help: str) -> None:
    from sila_core.model.hands import HAND_MODELS

    p.add_argument("--hand-model", choices=HAND_MODELS, default=None, metavar="NAME",
                   help=f"the simulated hand: {', '.join(HAND_MODELS)} (default: {default_help})")


def hand_for(flag: str | None, owner: str | None, what: str) -> str:
    """The hand a command simulates: --hand-model where given, else `owner`'s (a motion's or a
    policy's hand), else paper15. A flag that contradicts the owner is one line naming both."""
    if flag is not None and owner is not None and flag != owner:
        raise ConfigError(f"--hand-model {flag}: {what} is for hand model {owner!r}, expected the same hand")
    return flag or owner or "paper15"
