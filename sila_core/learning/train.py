"""Train PPO or SAC (Stable-Baselines3) to imitate a reference motion.

`train(config, motion, out_dir)` trains one policy and evaluates it periodically with the
fixed protocol of `sila_core.evaluation` (2000 steps from phase 0, no early termination), so
every point of the learning curve compares with retargeting and with the paper's Table II.

What a run writes into `out_dir` (each file atomically, so a crash leaves the previous version
readable):
    model.zip       the latest checkpoint, an SB3 zip with SiLa's metadata (sila_core.learning.checkpoints)
    best_model.zip  the checkpoint with the best evaluation so far
    curve.parquet   one row per evaluation: steps, wall seconds, reward, per-term sums
    config.json     the resolved TrainConfig
    run.json        seed, git commit, motion, versions, status (running/finished/pruned/failed)
"""

from __future__ import annotations

import json
import time
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sila_core.errors import ConfigError
from sila_core.evaluation import evaluate
from sila_core.learning.algorithms import build_model, make_vec_env, model_class
from sila_core.learning.checkpoints import (
    BEST_MODEL_FILE,
    CURVE_FILE,
    MODEL_FILE,
    POLICY_META,
    CurvePoint,
    PolicyController,
    TrainResult,
    read_curve,
    save_policy,
    write_curve,
)
from sila_core.learning.config import TrainConfig
from sila_core.learning.normalize import ObsNormalizer
from sila_core.motion import ReferenceMotion
from sila_core.util.io import git_commit, write_json


class _Progress:
    """A rich progress bar: steps, last evaluation, steps/s, ETA."""

    def __init__(self, total: int, label: str) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("reward {task.fields[reward]}"), TextColumn("{task.fields[sps]} steps/s"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), transient=False,
        )
        self._total = total
        self._task = self._bar.add_task(label, total=total, reward="-", sps="-")
        self._bar.start()

    def update(self, steps: int, sps: float, reward: float | None = None) -> None:
        fields_: dict[str, Any] = {"sps": f"{sps:.0f}"}
        if reward is not None:
            fields_["reward"] = f"{reward:.1f}"
        self._bar.update(self._task, completed=min(steps, self._total), **fields_)

    def close(self) -> None:
        self._bar.stop()


def train(
    config: TrainConfig,
    motion: ReferenceMotion,
    out_dir: Path | None = None,
    *,
    progress: bool = False,
    on_evaluation: Callable[[CurvePoint], bool] | None = None,
    resume: bool = False,
) -> TrainResult:
    """Train one policy; evaluate every `config.eval_every` steps (and at 0 and at the end).

    `on_evaluation(point)` is called after each evaluation; returning True stops training
    (TrainResult.pruned is True), e.g. for Optuna pruning. With `resume`, a PPO run that `out_dir`
    holds unfinished with the same config goes on from its last checkpoint (model, observation
    statistics, curve); SAC cannot resume, since its replay buffer is not checkpointed.
    """
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.utils import set_random_seed

    if not isinstance(config, TrainConfig):
        raise ConfigError(f"config: {type(config).__name__}, expected a TrainConfig")
    if not isinstance(motion, ReferenceMotion):
        raise ConfigError(f"motion: {type(motion).__name__}, expected a ReferenceMotion")
    torch.set_num_threads(1)
    set_random_seed(config.seed)
    out = Path(out_dir) if out_dir is not None else None
    checkpoint = resumable_checkpoint(config, out) if resume else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "config.json", config.to_dict())
    run_info: dict[str, Any] = {
        "seed": config.seed,
        "git_commit": git_commit(mark_dirty=True),
        "motion": motion.name,
        "motion_source": motion.source,
        "started_unix": time.time(),
        "status": "running",
        "versions": _versions(),
    }
    if out is not None:
        write_json(out / "run.json", run_info)

    venv = make_vec_env(config, motion)
    bar = _Progress(planned_steps(config)[0], f"{config.algo} {config.preset} {motion.name}") if progress else None
    curve: list[CurvePoint] = []
    state = {"pruned": False, "eval_seconds": 0.0, "best": -float("inf"), "next_eval": config.eval_every}
    start = time.perf_counter()
    model = None
    try:
        if checkpoint is None:
            model = build_model(config, venv)
        else:
            model, curve = _restore(config, checkpoint, venv)
            run_info["resumed_from_steps"] = int(model.num_timesteps)
            state["best"] = max(c.reward for c in curve)
            state["next_eval"] = curve[-1].steps + config.eval_every
            start -= curve[-1].wall_seconds
            state["eval_seconds"] = curve[-1].eval_seconds

        def normalizer() -> ObsNormalizer | None:
            return ObsNormalizer.from_vecnormalize(venv) if config.normalize_observations else None

        def do_eval(steps: int) -> CurvePoint:
            t0 = time.perf_counter()
            ctrl = PolicyController(model, normalizer(), config.env, features=config.policy_features)
            res = evaluate(ctrl, motion, config.eval_steps, config.env)
            state["eval_seconds"] += time.perf_counter() - t0
            point = CurvePoint(steps, time.perf_counter() - start, res.total, dict(res.term_sums), state["eval_seconds"])
            curve.append(point)
            if out is not None:
                # Checkpoint before the curve, so every curve row has its checkpoint on disk.
                extra = {"steps": steps, "reward": res.total, "vecnormalize": _running_statistics(venv)}
                save_policy(model, out / MODEL_FILE, config, ctrl.normalizer, extra)
                if config.checkpoint_best and res.total > state["best"]:
                    save_policy(model, out / BEST_MODEL_FILE, config, ctrl.normalizer, {"steps": steps, "reward": res.total})
                write_curve(out / CURVE_FILE, curve)
            state["best"] = max(state["best"], res.total)
            if bar is not None:
                bar.update(steps, _train_sps(point), res.total)
            if on_evaluation is not None and on_evaluation(point):
                state["pruned"] = True
            return point

        class _Callback(BaseCallback):
            def _on_step(self) -> bool:
                n = self.num_timesteps  # env (control) steps, all envs together
                if bar is not None and n % 500 < config.n_envs:
                    elapsed = time.perf_counter() - start - state["eval_seconds"]
                    bar.update(n, n / max(elapsed, 1e-9))
                if n >= state["next_eval"] and n < config.total_steps:
                    while state["next_eval"] <= n:
                        state["next_eval"] += config.eval_every
                    do_eval(n)
                    if state["pruned"]:
                        return False
                return True

        if checkpoint is None:
            do_eval(0)
        remaining = config.total_steps - int(model.num_timesteps)
        if not state["pruned"] and remaining > 0:
            model.learn(total_timesteps=remaining, callback=_Callback(), progress_bar=False,
                        reset_num_timesteps=checkpoint is None)
            if not state["pruned"]:
                do_eval(int(model.num_timesteps))
    except BaseException as exc:
        run_info["status"] = "failed"
        run_info["error"] = f"{type(exc).__name__}: {exc}"
        raise
    finally:
        if bar is not None:
            bar.close()
        venv.close()
        run_info["wall_seconds"] = time.perf_counter() - start
        if run_info["status"] == "running":
            run_info["status"] = "pruned" if state["pruned"] else "finished"
        if out is not None:
            run_info["curve_rows"] = len(curve)
            write_json(out / "run.json", run_info)

    last = curve[-1]
    best_path = out / BEST_MODEL_FILE if out is not None and config.checkpoint_best else None
    return TrainResult(
        final_reward=last.reward,
        final_term_sums=dict(last.term_sums),
        curve=curve,
        model_path=out / MODEL_FILE if out is not None else None,
        out_dir=out,
        pruned=bool(state["pruned"]),
        steps=last.steps,
        wall_seconds=run_info["wall_seconds"],
        best_reward=float(state["best"]),
        best_model_path=best_path,
    )


def planned_steps(config: TrainConfig) -> tuple[int, int]:
    """(env steps train() runs, the unit they come in). Training stops only between units: PPO
    collects whole rollouts of n_steps x n_envs, SAC steps all n_envs together (train_freq times
    between updates), so a budget that is not a multiple of the unit is rounded up to one."""
    p = config.algo_params
    if config.algo == "ppo":
        unit = int(p.get("n_steps", 2048)) * config.n_envs
    else:
        freq = p.get("train_freq", 1)
        unit = config.n_envs * (freq if isinstance(freq, int) and not isinstance(freq, bool) else 1)
    unit = max(1, unit)
    return -(-config.total_steps // unit) * unit, unit


def resumable_checkpoint(config: TrainConfig, out: Path | None) -> Path | None:
    """The checkpoint `train(..., resume=True)` goes on from, or None to start afresh.

    An unfinished run of the same config resumes; anything else in the folder is refused, so a
    resume never mixes two configurations."""
    if out is None or not (out / MODEL_FILE).is_file():
        return None
    try:
        stored = json.loads((out / "config.json").read_text())
        status = json.loads((out / "run.json").read_text()).get("status")
    except (OSError, ValueError):
        raise ConfigError(f"{out}: config.json or run.json unreadable, expected a run folder from `train`") from None
    if stored != json.loads(json.dumps(config.to_dict())):
        raise ConfigError(f"{out}: holds a run of another config, expected the same config to resume (or a new --out)")
    if status == "finished":
        raise ConfigError(f"{out}: the run there has finished, expected an unfinished run to resume")
    if config.algo != "ppo":
        raise ConfigError(f"resume: {config.algo} keeps its replay buffer in memory only, expected ppo")
    if not (out / CURVE_FILE).is_file():
        return None
    return out / MODEL_FILE


def _restore(config: TrainConfig, checkpoint: Path, venv: Any) -> tuple[Any, list[CurvePoint]]:
    with zipfile.ZipFile(checkpoint) as zf:
        meta = json.loads(zf.read(POLICY_META))
    stats = meta.get("vecnormalize")
    if config.normalize_observations:
        if not stats:
            raise ConfigError(f"{checkpoint}: no observation statistics, expected a checkpoint written by train()")
        venv.obs_rms.mean = np.asarray(stats["mean"], dtype=np.float64)
        venv.obs_rms.var = np.asarray(stats["var"], dtype=np.float64)
        venv.obs_rms.count = float(stats["count"])
    model = model_class(config).load(checkpoint, env=venv, device="cpu")
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    curve = [c for c in read_curve(checkpoint.parent / CURVE_FILE) if c.steps <= model.num_timesteps]
    return model, curve


def _running_statistics(venv: Any) -> dict[str, Any] | None:
    rms = getattr(venv, "obs_rms", None)
    if rms is None:
        return None
    return {"mean": np.asarray(rms.mean).tolist(), "var": np.asarray(rms.var).tolist(), "count": float(rms.count)}


def _train_sps(point: CurvePoint) -> float:
    t = point.wall_seconds - point.eval_seconds
    return point.steps / t if t > 0 else 0.0


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    return {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__, "gymnasium": gymnasium.__version__}
