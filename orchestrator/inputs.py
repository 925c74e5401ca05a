"""The orchestrator's input boundary: every user-supplied file and number is checked before any
work starts, so that a bad one is a one-line SiLaError naming it and what was expected, never a
traceback.


- Motion files: sila_core's readers (load_motion) raise MotionError naming the file for anything
  a damaged or foreign file holds (a string joint column, a 5000-digit number, 200k nested
  brackets, a frame duration outside [MIN_FRAME_S, MAX_FRAME_S]); here they are read once, up front.
- SB3 hyperparameters: ranges SB3 itself needs (it asserts n_steps > 1 mid-setup) or that make
  training meaningless (gamma inf, clip_range -1, SAC ent_coef -1), checked by key before any
  folder is made.
- Numbers on the command line: finite and in range (argparse types).
- Scores: an evaluation whose total or a term is not finite is an error, never a result.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.safe_yaml import shown
from sila_core.errors import ConfigError, PolicyError, SiLaError
from sila_core.motion.reference import MAX_FRAME_S, MIN_FRAME_S, check_motion

if TYPE_CHECKING:
    from sila_core.evaluation import EvaluationResult

__all__ = [
    "GAIN_MAX", "MAX_FRAME_S", "MIN_FRAME_S", "SB3_RANGES", "SEED_MAX", "STEPS_MAX", "check_creatable", "check_motion",
    "check_policy", "check_sb3_params", "check_sb3_value", "check_score", "load_motion_file", "number",
    "removed_on_error",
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

    try:
        load_policy(path)
    except SiLaError:
        raise
    except Exception as exc:  # zipfile, zlib, json and torch raise many kinds on a damaged zip
        raise PolicyError(f"{path}: not a readable policy ({type(exc).__name__}), expected an SB3 policy .zip "
                          "written by `sila-orchestrate train`") from None


# ---- SB3 hyperparameters -------------------------------------------------------------------------
# key -> (type, low, low_inclusive, high). Types: float accepts ints; int refuses floats.
SB3_RANGES: dict[str, tuple[type, float, bool, float]] = {
    "learning_rate": (float, 0.0, False, 1.0),
    "learning_rate_final": (float, 0.0, False, 1.0),
    "n_steps": (int, 2, True, 10**7),
    "batch_size": (int, 2, True, 10**7),
    "n_epochs": (int, 1, True, 10**4),
    "gamma": (float, 0.0, True, 1.0),
    "gae_lambda": (float, 0.0, True, 1.0),
    "clip_range": (float, 0.0, False, 10.0),
    "clip_range_vf": (float, 0.0, False, 1e6),
    "ent_coef": (float, 0.0, True, 10.0),
    "vf_coef": (float, 0.0, True, 1e3),
    "max_grad_norm": (float, 0.0, False, 1e6),
    "target_kl": (float, 0.0, False, 1e3),
    "tau": (float, 0.0, False, 1.0),
    "train_freq": (int, 1, True, 10**7),
    "gradient_steps": (int, 1, True, 10**6),
    "learning_starts": (int, 0, True, 10**9),
    "buffer_size": (int, 1, True, 10**8),
    "target_update_interval": (int, 1, True, 10**7),
    "sde_sample_freq": (int, -1, True, 10**7),
    "log_std_init": (float, -20.0, True, 5.0),
    "weight_decay": (float, 0.0, True, 1.0),
    "action_init_gain": (float, 0.0, True, 100.0),
    "actor_delay_updates": (int, 1, True, 10**4),
    "actor_lr_scale": (float, 0.0, False, 1e3),
    "learning_rate_anneal_steps": (int, 1, True, 10**10),
    "stats_window_size": (int, 1, True, 10**6),
}


def _auto_ent_coef(value: Any) -> bool:
    """SAC's ent_coef may be "auto" or "auto_<initial>" with a positive initial value."""
    if not isinstance(value, str):
        return False
    if value == "auto":
        return True
    head, _, init = value.partition("_")
    try:
        return head == "auto" and 0 < float(init) < 1e3
    except ValueError:
        return False


def check_sb3_value(key: str, value: Any, where: str, algo: str | None = None) -> None:
    """Raise ConfigError unless `value` is in the range SB3 (and sense) needs for `key`."""
    if key not in SB3_RANGES or value is None:
        return
    if key == "ent_coef" and algo != "ppo" and _auto_ent_coef(value):
        return
    if key == "gradient_steps" and value == -1:  # SB3: as many gradient steps as env steps
        return
    tp, low, low_inclusive, high = SB3_RANGES[key]
    ok_type = isinstance(value, int) if tp is int else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok_type or (tp is float and not math.isfinite(value)):
        what = "an integer" if tp is int else "a finite number"
        extra = ' (or "auto" for SAC)' if key == "ent_coef" else ""
        raise ConfigError(f"{where}: {shown(value)}, expected {what}{extra} in {_interval(low, low_inclusive, high)}")
    if (value < low if low_inclusive else value <= low) or value > high:
        raise ConfigError(f"{where}: {shown(value)}, expected a value in {_interval(low, low_inclusive, high)}")


def _interval(low: float, inclusive: bool, high: float) -> str:
    return f"{'[' if inclusive else '('}{low:g}, {high:g}]"


def check_sb3_params(params: Mapping[str, Any], where: str, algo: str | None = None) -> None:
    for key, value in params.items():
        check_sb3_value(key, value, f"{where}.{key}", algo)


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


# ---- outputs -------------------------------------------------------------------------------------
def check_creatable(path: Path, what: str) -> None:
    """Raise ConfigError unless `path` is absent (and creatable) or an existing folder; creates nothing."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{what} {path}: is a file, expected a folder (or a new name)")
    probe = path
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"{what} {path}: {probe} is a file, expected a folder to create {path.name} in")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(f"{what} {path}: {probe} is not writable")


@contextmanager
def removed_on_error(folder: Path) -> Iterator[None]:
    """Remove `folder` if it did not exist before and the block raises an error (nothing left behind).
    Not on Ctrl-C: an interrupted run's partial output is the user's to keep."""
    existed = folder.exists()
    try:
        yield
    except Exception:
        if not existed:
            shutil.rmtree(folder, ignore_errors=True)
        raise
