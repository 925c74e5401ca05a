"""`sila-orchestrate train MOTION`: train one PPO or SAC policy and write it to --out."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from orchestrator.inputs import (
    SEED_MAX,
    STEPS_MAX,
    add_hand_model_argument,
    check_sb3_value,
    hand_for,
    load_motion_file,
    number,
)
from sila_core.errors import ConfigError, SiLaError
from sila_core.learning import ALGOS, BEST_MODEL_FILE, CURVE_FILE, MODEL_FILE, PRESETS, TrainConfig, train
from sila_core.learning.train import planned_steps, resumable_checkpoint
from sila_core.legibility import word_steps
from sila_core.motion import ReferenceMotion
from sila_core.motion.words import SpellingConfig, compose
from sila_core.util.io import check_output_file, check_output_folder, remove_created
from sila_core.util.lock import claim_folder

NAME = "train"
# What a finished or unfinished run leaves in its folder.
RUN_FILES = (MODEL_FILE, BEST_MODEL_FILE, CURVE_FILE, "config.json", "run.json")
HELP = "Train a PPO or SAC policy to imitate a motion; writes model.zip, config, run info and curve.parquet."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("motion", help="motion file (SiLa Parquet or DeepMimic JSON), or word:TEXT for a composed word "
                                  "(with --preset spell, the motion the policy is evaluated on)")
    # Algorithm and preset are validated by TrainConfig, so the message is SiLa's one line.
    p.add_argument("--algo", default="ppo", help=f"one of {', '.join(ALGOS)} (default ppo)")
    p.add_argument("--preset", default="fast", help=f"one of {', '.join(PRESETS)} (default fast)")
    p.add_argument("--steps", type=number(1, STEPS_MAX, integer=True), default=None,
                   help="env steps to train (default: the preset's, 200000)")
    p.add_argument("--seed", type=number(0, SEED_MAX, integer=True), default=0, help="random seed (default 0)")
    p.add_argument("--n-envs", type=number(1, 256, integer=True), default=None, help="parallel envs (default: the preset's)")
    p.add_argument("--env-workers", type=number(0, 256, integer=True), default=None,
                   help="worker processes that step the training envs through shared memory "
                        "(default: the preset's, 0 = in this process)")
    p.add_argument("--async-rollouts", action=argparse.BooleanOptionalAction, default=None,
                   help="PPO: a worker process collects each rollout while this one learns from the one before "
                        "(one update stale; default: the preset's)")
    p.add_argument("--overlap-updates", action=argparse.BooleanOptionalAction, default=None,
                   help="SAC: each gradient step runs while the env workers step the envs "
                        "(default: the preset's)")
    p.add_argument("--eval-every", type=number(1, STEPS_MAX, integer=True), default=None,
                   help="env steps between evaluations (default: the preset's)")
    p.add_argument("--hidden", default=None, help="MLP hidden sizes, comma-separated, e.g. 1024,512")
    p.add_argument("--set", action="append", default=[], metavar="KEY=JSON",
                   help="override an SB3 parameter, e.g. --set learning_rate=1e-4 (repeatable)")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder, created (default artifacts/runs/MOTION-ALGO-PRESET-sSEED)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--resume", action="store_true",
                   help="go on with the unfinished PPO run in --out (same config) from its last checkpoint")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run already in --out (and an existing --record file) instead of refusing")
    p.add_argument("--record", metavar="FILE.rrd", default=None,
                   help="after training, evaluate the final policy once more and write a Rerun recording of it")
    add_hand_model_argument(p, "the motion's own; paper15 for word:TEXT and the authors' files")


def _overrides(args: argparse.Namespace) -> dict:
    over: dict = {"seed": args.seed}
    if args.steps is not None:
        over["total_steps"] = args.steps
    if args.n_envs is not None:
        over["n_envs"] = args.n_envs
    if args.env_workers is not None:
        over["env_workers"] = args.env_workers
    if args.async_rollouts is not None:
        over["async_rollouts"] = args.async_rollouts
    if args.overlap_updates is not None:
        over["overlap_updates"] = args.overlap_updates
    if args.eval_every is not None:
        over["eval_every"] = args.eval_every
    if args.hidden:
        try:
            sizes = tuple(int(x) for x in args.hidden.split(","))
        except ValueError:
            sizes = ()
        if not sizes or not all(1 <= n <= 65536 for n in sizes):
            raise ConfigError(f"--hidden: {args.hidden[:60]!r}, expected comma-separated integers 1..65536 such as 1024,512")
        over["hidden_sizes"] = sizes
    params = {}
    for item in args.set:
        key, sep, raw = item.partition("=")
        if not sep:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE")
        try:
            params[key] = json.loads(raw)
        except (json.JSONDecodeError, RecursionError):
            params[key] = raw  # a bare string such as ent_coef=auto
        except ValueError:  # an integer of more digits than Python converts
            raise ConfigError(f"--set {key[:40]}: {raw[:40]!r}..., expected a number or a string") from None
    if params:
        over["algo_params"] = params
    return over


def _checked_config(args: argparse.Namespace, defaults: dict | None = None) -> TrainConfig:
    over = {**(defaults or {}), **_overrides(args)}
    # Under the name the user wrote; TrainConfig checks the same ranges, the preset's values included.
    for key, value in over.get("algo_params", {}).items():
        check_sb3_value(key, value, f"--set {key}", args.algo)
    return TrainConfig.from_preset(args.algo, args.preset, **over)


def run(args: argparse.Namespace) -> int:
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite: expected one of them (go on with the run in --out, or replace it)")
    record = None
    if getattr(args, "record", None):  # a bad path fails before training
        record = check_output_file(args.record, "--record", (".rrd",), overwrite=args.overwrite,
                                   inputs=(args.motion,), error=ConfigError)
    motion = _motion(args.motion, getattr(args, "hand_model", None))
    # A word is scored over its own duration, not 2000 steps of open hand after it.
    defaults: dict = {} if motion.loop else {"eval_steps": min(2000, word_steps(motion))}
    if motion.hand_model != "paper15":
        defaults["env"] = {"sim": {"hand_model": motion.hand_model}}
    config = _checked_config(args, defaults)
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", motion.name)[:60].lstrip(".") or "motion"  # embedded text: not a path
    out = args.out or Path("artifacts") / "runs" / f"{name}-{config.algo}-{config.preset}-s{config.seed}"
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: is a file, expected a folder (or a new name)")
    check_output_folder(out, "--out", error=ConfigError)
    lock = claim_folder(out, "train --out")
    try:
        result = _train_locked(args, config, motion, out, lock.created)
    finally:
        lock.release()
    why = "" if result.steps <= config.total_steps else f" (--steps {config.total_steps}, {_units(config)})"
    print(
        f"{config.algo} ({config.preset}) on {motion.name}: {result.final_reward:.1f} / {config.eval_steps} "
        f"after {result.steps} steps{why} in {result.wall_seconds:.0f} s (best {result.best_reward:.1f}); wrote {out}"
    )
    if record is not None and result.model_path is not None:
        _record_final_policy(config, motion, result.model_path, record)
    return 0


def _train_locked(args: argparse.Namespace, config: TrainConfig, motion: ReferenceMotion, out: Path,
                  created: Path | None):  # noqa: ANN202 - a TrainResult
    """Refuse to replace or mix runs, then train into `out` (whose lock the caller holds)."""
    try:
        held = [f for f in RUN_FILES if (out / f).exists()]
        if args.resume:
            if not held:
                raise ConfigError(f"--resume: {out} holds no run, expected the folder of an unfinished `train` "
                                  "(leave out --resume to start one)")
            if resumable_checkpoint(config, out) is None:  # refuses another config or a finished run
                raise ConfigError(f"--resume: {out} holds no checkpoint to go on from, expected model.zip and "
                                  "curve.parquet of an unfinished run (use --overwrite to start afresh)")
        elif held and not args.overwrite:
            raise ConfigError(f"--out {out}: holds a run ({', '.join(held)}), expected a new folder "
                              "(or --resume to go on with it, --overwrite to replace it)")
        elif held:
            for f in held:  # nothing of the old run may pass for part of the new one
                (out / f).unlink()
        planned = planned_steps(config)[0]
        if planned > config.total_steps:
            print(f"note: --steps {config.total_steps} runs as {planned} ({_units(config)})", file=sys.stderr)
        try:
            return train(config, motion, out, progress=not args.no_progress, resume=args.resume)
        except SiLaError:
            raise
        except (AssertionError, ValueError) as exc:  # SB3 checks its arguments as it builds the model
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"{config.algo} {config.preset}: SB3 refused the configuration ({first[:160]})") from None
    except Exception:  # not on Ctrl-C: an interrupted run's partial output is the user's to keep
        remove_created(created)
        raise


def _units(config: TrainConfig) -> str:
    unit = planned_steps(config)[1]
    what = "rollouts of n_steps x n_envs" if config.algo == "ppo" else "steps of all n_envs together"
    return f"training stops only between whole {what} = {unit} env steps"


def _motion(spec: str, hand: str | None) -> ReferenceMotion:
    if spec.startswith("word:"):
        return compose(spec[len("word:"):], SpellingConfig(rate=6.0), hand or "paper15")
    motion = load_motion_file(spec)
    hand_for(hand, motion.hand_model, f"motion {spec}")
    return motion


def _record_final_policy(config: TrainConfig, motion: ReferenceMotion, model_path: Path, record: Path) -> None:
    """Score the saved final policy with the evaluation protocol and record that episode."""
    from orchestrator.recordings import evaluation_metadata, write_evaluation_recording
    from sila_core.learning import evaluate_policy

    evaluation = evaluate_policy(model_path, motion, config.eval_steps)
    hyper = {k: v for k, v in config.to_dict().items() if k != "env"}
    meta = evaluation_metadata(evaluation, algorithm=config.algo, seed=config.seed, env_config=config.env,
                               hyperparameters=hyper, policy=str(model_path))
    print(f"recording: {write_evaluation_recording(evaluation, record, meta)}")
