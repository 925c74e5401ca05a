"""Why absolute-target PPO (the paper's formulation) learns slowly: one factor at a time.

Every variant starts from the configuration W, the `paper` preset (absolute PD targets = action + 1,
the paper's reward, observation and 2000-step evaluation) with 256/256, 8 envs, learning rate
3e-4, log_std_init -1, n_steps 256, batch 512, 5 epochs, gamma 0.95, and changes one thing:

    W               as above
    paper_lr        the `paper` preset's learning rate, 3e-6
    log_std_0       the `paper` preset's exploration noise, SB3's log_std_init 0 (1 rad)
    no_obs_norm     no running normalisation of the observation (phase and joint state raw)
    episode_500     500-step training episodes (random start) instead of 2000
    fixed_start     every training episode starts at phase 0 instead of a random phase
    init_mean_pose  the initial mean action is the motion's mean pose instead of 1 rad everywhere
                    (the action layer's bias; its weights keep SB3's gain 0.01)

Besides the score every --eval-every steps it records, per PPO update, what SB3 logs about the
value function (explained variance, value loss) and, from the rollout buffer, the fraction of
sampled action components that the env clips to [0, 2] rad.

    python benchmarks/paper_diagnosis.py                         # all variants, letter A: ~40 min
    python benchmarks/paper_diagnosis.py --variants W no_obs_norm --steps 200000

Writes artifacts/benchmarks/paper_diagnosis.parquet (curves) and paper_diagnosis_updates.parquet.
"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from stable_baselines3.common.logger import KVWriter

from sila_core.learning import TrainConfig, train
from sila_core.motion import load_motion
from sila_core.util.io import git_commit

# The module, not the function `sila_core.learning.train` that the package exports under its name.
train_module = importlib.import_module("sila_core.learning.train")

W_PARAMS = {"learning_rate": 3e-4, "log_std_init": -1.0, "n_steps": 256, "batch_size": 512, "n_epochs": 5,
            "gamma": 0.95}
VARIANTS = ("W", "paper_lr", "log_std_0", "no_obs_norm", "episode_500", "fixed_start", "init_mean_pose")


def variant_config(name: str, steps: int, eval_every: int, seed: int) -> TrainConfig:
    params = dict(W_PARAMS)
    overrides: dict[str, Any] = {}
    if name == "paper_lr":
        params["learning_rate"] = 3e-6
    if name == "log_std_0":
        params["log_std_init"] = 0.0
    if name == "no_obs_norm":
        overrides["normalize_observations"] = False
    if name == "episode_500":
        overrides["env"] = {"episode_steps": 500}
    if name == "fixed_start":
        overrides["env"] = {"random_start": False}
    return TrainConfig.from_preset("ppo", "paper", hidden_sizes=(256, 256), n_envs=8, total_steps=steps,
                                   eval_every=eval_every, seed=seed, algo_params=params, **overrides)


class _UpdateRecorder(KVWriter):
    """Keeps each PPO update's logged values with its rollout's clipped fraction."""

    def __init__(self, variant: str) -> None:
        self.variant = variant
        self.model: Any = None
        self.rows: list[dict[str, Any]] = []

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0) -> None:
        # The rollout buffer still holds the rollout this update trained on; the env maps each
        # action a to the target a + 1 and clips it to [0, 2], i.e. clips wherever |a| > 1.
        actions = np.asarray(self.model.rollout_buffer.actions)
        row = {"variant": self.variant, "env_steps": int(self.model.num_timesteps),
               "clipped_fraction": float(np.mean(np.abs(actions) > 1.0))}
        for key in ("train/explained_variance", "train/value_loss", "train/std", "train/approx_kl",
                    "train/clip_fraction", "train/entropy_loss"):
            if key in key_values:
                row[key.split("/", 1)[1]] = float(key_values[key])
        self.rows.append(row)

    def close(self) -> None:
        pass


def run_variant(name: str, motion: Any, args: argparse.Namespace) -> tuple[list[dict], list[dict], float]:
    config = variant_config(name, args.steps, args.eval_every, args.seed)
    recorder = _UpdateRecorder(name)
    original = train_module.build_model

    def build(cfg: TrainConfig, venv: Any) -> Any:
        import torch
        from stable_baselines3.common.logger import Logger

        model = original(cfg, venv)
        recorder.model = model
        model.set_logger(Logger(folder=None, output_formats=[recorder]))
        if name == "init_mean_pose":
            with torch.no_grad():
                mean_pose = np.asarray(motion.angles, dtype=np.float32).mean(axis=0)
                model.policy.action_net.bias.copy_(torch.as_tensor(mean_pose - 1.0))
        return model

    train_module.build_model = build
    t0 = time.perf_counter()
    try:
        result = train(config, motion, None)
    finally:
        train_module.build_model = original
    wall = time.perf_counter() - t0
    curve = [{"variant": name, "env_steps": p.steps, "reward": p.reward, "wall_seconds": p.wall_seconds}
             for p in result.curve]
    return curve, recorder.rows, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--motion", default="../shared/data/deepmimic_motions/A.txt")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument("--steps", type=int, default=400_000)
    parser.add_argument("--eval-every", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="artifacts/benchmarks")
    args = parser.parse_args()
    motion = load_motion(args.motion)
    ref = np.asarray(motion.angles)
    print(f"motion {motion.name}: {ref.shape[0]} frames; reference angles within 0.37 rad (W's 1 std) of a "
          f"limit: {np.mean((ref < 0.37) | (ref > 1.63)):.1%}; mean pose {np.round(ref.mean(axis=0), 2).tolist()}")
    curves, updates = [], []
    for name in args.variants:
        curve, rows, wall = run_variant(name, motion, args)
        curves += curve
        updates += rows
        scores = " ".join(f"{c['env_steps'] // 1000}k:{c['reward']:.1f}" for c in curve)
        logged = [r for r in rows if "explained_variance" in r] or [{}]  # SB3 dumps once before training
        first, last = logged[0], logged[-1]
        print(f"{name:15s} {scores} | {wall:.0f} s | clipped {first.get('clipped_fraction', float('nan')):.1%}"
              f" -> {last.get('clipped_fraction', float('nan')):.1%} | explained variance "
              f"{first.get('explained_variance', float('nan')):.2f} -> {last.get('explained_variance', float('nan')):.2f}"
              f" | value loss {first.get('value_loss', float('nan')):.3g} -> {last.get('value_loss', float('nan')):.3g}",
              flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {b"git_commit": git_commit(mark_dirty=True).encode(), b"motion": motion.name.encode()}
    pq.write_table(pa.Table.from_pylist(curves).replace_schema_metadata(meta), out / "paper_diagnosis.parquet")
    # Every update's columns: SB3 logs no train/ values before its first update, so the first row
    # has fewer keys than the rest and would otherwise fix a narrower schema.
    keys = list(dict.fromkeys(k for row in updates for k in row))
    updates = [{k: row.get(k) for k in keys} for row in updates]
    pq.write_table(pa.Table.from_pylist(updates).replace_schema_metadata(meta), out / "paper_diagnosis_updates.parquet")
    print(f"wrote {out / 'paper_diagnosis.parquet'} and {out / 'paper_diagnosis_updates.parquet'}")


if __name__ == "__main__":
    main()
