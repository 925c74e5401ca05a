"""The ranges SB3 hyperparameters must lie in: ranges SB3 itself needs (it asserts n_steps > 1
mid-setup) or that make training meaningless (gamma inf, clip_range -1, SAC ent_coef -1).

Checked by key, before any model or folder is made, by `TrainConfig` and by the orchestrator's
specs and `train --set`, so that each names the key where its user wrote it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from sila_core.errors import ConfigError, shown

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
    # An int is always finite (and math.isfinite would overflow on a 400-digit one).
    if isinstance(value, bool) or not ok_type or (isinstance(value, float) and not math.isfinite(value)):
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
