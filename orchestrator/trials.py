"""What one trial does, inside a Ray worker: PD gains, one training search point, or one grid cell.

`run_trial(spec, request, ctx)` returns a TrialOutcome or raises; the driver turns a raise, a
NaN objective or a dead worker into a failed row. Nothing here talks to Optuna: intermediate
values for pruning go through `ctx.mailbox` (orchestrator.backends.ray.Mailbox).

A trial never touches the driver's files: on a cluster its worker has a disk of its own. It gets
its motions from the driver (`TrialContext.motions`), writes its model and recording into a
temporary folder of its own, and returns their bytes with its outcome (`TrialOutcome.artifacts`),
which Ray carries back through its object store; the driver writes them into the sweep folder
(`write_artifacts`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import socket
import tempfile
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.inputs import SEED_MAX, load_motion_file
from orchestrator.results import TERM_COLUMNS, utc_now
from orchestrator.spec import GridSpec, SweepSpec, TrainSpec
from sila_core.errors import ConfigError
from sila_core.motion import ReferenceMotion, random_motion, shipped_motion_path

if TYPE_CHECKING:  # for annotations; the functions import sila_core.learning where they use it
    from sila_core.learning import TrainConfig

RETARGETING = "retargeting"


@dataclass(frozen=True)
class TrialRequest:
    study: str
    trial_id: str
    index: int  # position in its study; what testing.inject_failure.trial_index names
    params: dict[str, Any]
    optuna_number: int | None = None


@dataclass(frozen=True)
class TrialContext:
    recordings: str  # none | best | all
    first_study: str
    mailbox: Any = None  # ray_backend.Mailbox when the search prunes
    # Every motion the sweep names by path, loaded by the driver: a worker on another node cannot
    # read the driver's files. shipped: and random: motions are made where they are used.
    motions: dict[str, ReferenceMotion] = field(default_factory=dict)


@dataclass(frozen=True)
class Artifact:
    """A file a trial made, for the driver to write at `path` (relative to the sweep folder)."""

    path: str
    data: bytes
    sha256: str

    @classmethod
    def of(cls, path: str, file: Path) -> Artifact:
        data = file.read_bytes()
        return cls(path, data, hashlib.sha256(data).hexdigest())


@dataclass(frozen=True)
class TrialOutcome:
    objective: float
    values: dict[str, Any]  # trials.parquet columns; model_path/recording_path relative to the sweep folder
    curve: list[dict[str, Any]] = field(default_factory=list)  # curves.parquet rows
    pruned: bool = False
    started_at: datetime | None = None
    ended_at: datetime | None = None
    host: str = ""
    artifacts: tuple[Artifact, ...] = ()

# Columns that hold an artifact's path: relative in a TrialOutcome, absolute once the driver wrote it.
ARTIFACT_COLUMNS = ("model_path", "recording_path")


def write_artifacts(folder: Path, artifacts: tuple[Artifact, ...], values: dict[str, Any]) -> None:
    """Write a trial's files under `folder` (each atomically) and make its path columns point at
    them. A file whose bytes do not match its digest is an error: nothing of it is written."""
    from sila_core.util.io import atomic_write

    for art in artifacts:
        target = (folder / art.path).resolve()
        if folder.resolve() not in target.parents or hashlib.sha256(art.data).hexdigest() != art.sha256:
            raise ConfigError(f"artifact {art.path!r}: damaged in transfer or outside the sweep folder")
        target.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(target, lambda tmp, data=art.data: Path(tmp).write_bytes(data))
    for column in ARTIFACT_COLUMNS:
        if values.get(column):
            values[column] = str(folder.resolve() / values[column])


def _collect_artifacts(staging: Path) -> tuple[Artifact, ...]:
    return tuple(Artifact.of(f.relative_to(staging).as_posix(), f) for f in sorted(staging.rglob("*")) if f.is_file())


# ---- motions ---------------------------------------------------------------------------------
def resolve_motion(ref: str, base_dir: str, hand: str = "paper15") -> ReferenceMotion:
    """`shipped:A`, `random:SEED` or a path (relative to the spec's folder), for the sweep's hand."""
    if ref.startswith("random:"):
        seed = ref.split(":", 1)[1]
        if not (seed.isascii() and seed.isdigit() and len(seed) <= 10 and int(seed) <= SEED_MAX):
            raise ConfigError(f"motion {ref[:60]!r}: expected random:SEED with an integer seed 0..{SEED_MAX}")
        return random_motion(int(seed), hand=hand)
    if ref.startswith("shipped:"):
        motion = load_motion_file(shipped_motion_path(ref.split(":", 1)[1]))
    else:
        path = Path(ref)
        motion = load_motion_file(path if path.is_absolute() else Path(base_dir) / path)
    if motion.hand_model != hand:
        raise ConfigError(f"motion {ref[:80]}: is for hand model {motion.hand_model!r}, expected one for "
                          f"{hand!r} (the spec's hand_model)")
    return motion


def trial_motion(ref: str, spec: SweepSpec, ctx: TrialContext) -> ReferenceMotion:
    """The motion `ref` names: the driver's copy when it is a file, else made here."""
    if ref in ctx.motions:
        return ctx.motions[ref]
    return resolve_motion(ref, spec.base_dir, spec.hand_model)


def sweep_motions(spec: SweepSpec) -> dict[str, ReferenceMotion]:
    """Every motion the sweep names by path, loaded once in the driver (a missing or bad file fails
    here, before Ray starts)."""
    refs = []
    if spec.hyperparameter is not None:
        refs.append(spec.hyperparameter.motion)
    if spec.grid is not None:
        refs += [grid_motion_ref(spec.grid, letter, spec.base_dir) for letter in spec.grid.letters]
    for ref in refs:
        if ref.startswith("shipped:") and spec.hand_model != "paper15":
            raise ConfigError(f"motion {ref}: SiLa's shipped letters are paper15's, expected motion files or "
                              f"random:SEED for hand model {spec.hand_model!r}")
        if ref.startswith("random:"):  # a bad random:SEED fails here, not in every trial
            resolve_motion(ref, spec.base_dir, spec.hand_model)
    return {ref: resolve_motion(ref, spec.base_dir, spec.hand_model) for ref in dict.fromkeys(refs)
            if not ref.startswith(("shipped:", "random:"))}


def grid_motion_ref(grid: GridSpec, letter: str, base_dir: str) -> str:
    if grid.motions == "shipped":
        return f"shipped:{letter}"
    folder = Path(grid.motions)
    folder = folder if folder.is_absolute() else Path(base_dir) / folder
    for suffix in (".parquet", ".txt", ".json"):
        if (folder / f"{letter}{suffix}").exists():
            return str(folder / f"{letter}{suffix}")
    raise ConfigError(f"grid.motions: no {letter}.parquet, {letter}.txt or {letter}.json in {folder}")


# ---- the trial -------------------------------------------------------------------------------
def _inject(spec: SweepSpec, request: TrialRequest, ctx: TrialContext) -> str | None:
    inj = spec.testing.inject_failure
    if inj is None or request.study != ctx.first_study or request.index != inj.trial_index:
        return None
    if inj.mode == "raise":
        raise RuntimeError(f"injected failure (testing.inject_failure) in trial {request.trial_id}")
    if inj.mode == "exit":
        os._exit(17)  # the worker process dies without a Python exception
    return "nan"


def run_trial(spec: SweepSpec, request: TrialRequest, ctx: TrialContext) -> TrialOutcome:
    from orchestrator.backends.ray import in_worker_setup

    started = utc_now()
    in_worker_setup(uses_torch=spec.kind != "pd_tuning")
    if spec.testing.trial_delay_s:
        time.sleep(spec.testing.trial_delay_s)
    nan = _inject(spec, request, ctx) == "nan"
    staging = Path(tempfile.mkdtemp(prefix=f"sila-{request.trial_id}-"))
    try:
        if spec.kind == "pd_tuning":
            out = _pd_trial(spec, request, ctx, staging)
        elif request.params.get("algo") == RETARGETING:
            out = _retargeting_trial(spec, request, ctx, staging)
        else:
            out = _training_trial(spec, request, ctx, staging)
        artifacts = _collect_artifacts(staging)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    objective = math.nan if nan else out.objective
    return TrialOutcome(objective, out.values, out.curve, out.pruned, started, utc_now(), socket.gethostname(), artifacts)


def recording_path(trial_id: str) -> str:
    """Where a trial's recording goes, relative to the sweep folder."""
    return f"recordings/{trial_id}.rrd"


def write_recording(result: Any, path: Path, metadata: dict[str, Any]) -> Path:
    """The recording writer, imported here: rerun takes about a second to import, and most trials
    write no recording."""
    from orchestrator.recordings import write_evaluation_recording

    path.parent.mkdir(parents=True, exist_ok=True)
    return write_evaluation_recording(result, path, metadata)


def _pd_trial(spec: SweepSpec, request: TrialRequest, ctx: TrialContext, staging: Path) -> TrialOutcome:
    from sila_core.control.pd_tuning import control_error

    pd = spec.pd_tuning
    assert pd is not None
    kp, kd = float(request.params["kp"]), float(request.params["kd"])
    err, result = control_error(kp, kd, pd.motion_seed, pd.steps, spec.hand_model)
    values: dict[str, Any] = {
        "kp": kp,
        "kd": kd,
        "gain_bound": float(request.params["gain_bound"]),
        "motion": f"random:{pd.motion_seed}",
        "eps_pose": err.eps_pose,
        "eps_vel": err.eps_vel,
        "env_steps": err.steps,
        **_terms(result.term_sums),
    }
    if ctx.recordings == "all":
        meta = {"sweep": spec.name, "trial_id": request.trial_id, "kp": kp, "kd": kd}
        write_recording(result, staging / recording_path(request.trial_id), meta)
        values["recording_path"] = recording_path(request.trial_id)
    return TrialOutcome(err.eps_control, values)


def _terms(term_sums: dict[str, float]) -> dict[str, float]:
    return {col: float(term_sums[col[len("term_") :]]) for col in TERM_COLUMNS if col[len("term_") :] in term_sums}


def _retargeting_trial(spec: SweepSpec, request: TrialRequest, ctx: TrialContext, staging: Path) -> TrialOutcome:
    from sila_core.evaluation import evaluate_retargeting

    grid = spec.grid
    assert grid is not None
    letter = request.params["letter"]
    ref = grid_motion_ref(grid, letter, spec.base_dir)
    from sila_core.env import EnvConfig
    from sila_core.sim import SimConfig

    result = evaluate_retargeting(trial_motion(ref, spec, ctx), grid.eval_steps,
                                  EnvConfig(sim=SimConfig(hand_model=spec.hand_model)))
    values = {"letter": letter, "algo": RETARGETING, "motion": ref, "env_steps": 0, **_terms(result.term_sums)}
    if ctx.recordings == "all":
        meta = {"sweep": spec.name, "trial_id": request.trial_id, "letter": letter, "controller": RETARGETING}
        write_recording(result, staging / recording_path(request.trial_id), meta)
        values["recording_path"] = recording_path(request.trial_id)
    return TrialOutcome(result.total, values)


def _training_trial(spec: SweepSpec, request: TrialRequest, ctx: TrialContext, staging: Path) -> TrialOutcome:
    from sila_core.learning import evaluate_policy, train

    params = dict(request.params)
    if spec.kind == "hyperparameter":
        hp = spec.hyperparameter
        assert hp is not None
        algo, motion_ref, seeds, tspec = hp.algo, hp.motion, hp.seeds, hp.train
        algo_params = {k: params[k] for k in hp.space}
        letter = None
    else:
        grid = spec.grid
        assert grid is not None
        algo, letter, seeds = params["algo"], params["letter"], (int(params["seed"]),)
        motion_ref = grid_motion_ref(grid, letter, spec.base_dir)
        tspec = grid.train_for(algo)
        algo_params = {}
    motion = trial_motion(motion_ref, spec, ctx)
    model_dir = staging / "models" / request.trial_id
    rewards, curve_rows, terms, pruned, steps, model_path = [], [], {}, False, 0, None
    for k, seed in enumerate(seeds):
        config = trial_config(spec, algo, tspec, seed, algo_params)
        out_dir = model_dir / f"seed{seed}" if len(seeds) > 1 else model_dir
        # Prune on the first seed's curve only: later seeds have no comparable running value.
        report = _pruning_callback(ctx, request.trial_id, config.total_steps) if k == 0 else None
        result = train(config, motion, out_dir, on_evaluation=report)
        rewards.append(result.final_reward)
        steps += result.steps
        terms = result.final_term_sums if k == 0 else terms
        model_path = model_path or result.model_path
        for p in result.curve:
            curve_rows.append(
                {"trial_id": request.trial_id, "letter": letter, "algo": algo, "seed": seed, "env_steps": p.steps,
                 "wall_seconds": p.wall_seconds, "reward": p.reward, **_terms(p.term_sums)}
            )
        if result.pruned:
            pruned = True
            break
    mean = sum(rewards) / len(rewards)
    std = math.sqrt(sum((r - mean) ** 2 for r in rewards) / len(rewards)) if len(rewards) > 1 else 0.0
    values: dict[str, Any] = {
        "algo": algo,
        "letter": letter,
        "seed": int(seeds[0]),
        "seeds": [int(s) for s in seeds],
        "motion": motion_ref,
        "reward_std": std,
        "env_steps": steps,
        "model_path": Path(model_path).relative_to(staging).as_posix() if model_path else None,
        **_terms(terms),
        **{k: v for k, v in algo_params.items()},
    }
    if ctx.recordings == "all" and model_path is not None:
        result_eval = evaluate_policy(model_path, motion)
        meta = {"sweep": spec.name, "trial_id": request.trial_id, "algo": algo, "letter": letter or ""}
        write_recording(result_eval, staging / recording_path(request.trial_id), meta)
        values["recording_path"] = recording_path(request.trial_id)
    return TrialOutcome(mean, values, curve_rows, pruned)


def trial_config(spec: SweepSpec, algo: str, tspec: TrainSpec, seed: int, algo_params: dict[str, Any]) -> TrainConfig:
    """The TrainConfig a training trial of this sweep runs (raises ConfigError for a bad key)."""
    from sila_core.learning import TrainConfig

    overrides = tspec.config_overrides(seed, algo_params)
    if spec.grid is not None:
        overrides["eval_steps"] = spec.grid.eval_steps  # the same protocol as the retargeting row
    if spec.hand_model != "paper15":
        env = dict(overrides.get("env") or {})
        overrides["env"] = {**env, "sim": {**dict(env.get("sim") or {}), "hand_model": spec.hand_model}}
    return TrainConfig.from_preset(algo, tspec.preset, **overrides)


def _pruning_callback(ctx: TrialContext, trial_id: str, total_steps: int) -> Any:
    if ctx.mailbox is None:
        return None
    mailbox = ctx.mailbox

    def on_evaluation(point: Any) -> bool:
        # Only evaluations strictly inside the budget are intermediate values:
        # - step 0 scores the untrained policy, the same for every trial of a seed; Optuna's median
        #   pruner compares a trial's BEST value so far, so reporting it would stop all pruning;
        # - the final evaluation is the objective: a trial that trained its whole budget is complete.
        if point.steps <= 0 or point.steps >= total_steps:
            return False
        return mailbox.report(trial_id, int(point.steps), float(point.reward))

    return on_evaluation


def record_best(spec: SweepSpec, row: dict[str, Any], ctx: TrialContext, model: bytes | None = None) -> tuple[Artifact, ...]:
    """Re-create the evaluation of a finished trial and make its recording (for --recordings best).

    `model`: a training trial's model.zip, sent by the driver (the worker may be on another node)."""
    from orchestrator.backends.ray import in_worker_setup

    meta = {k: row[k] for k in ("trial_id", "study", "objective", "kp", "kd", "letter", "algo", "seed") if row.get(k) is not None}
    meta["sweep"] = spec.name
    staging = Path(tempfile.mkdtemp(prefix=f"sila-{row['trial_id']}-"))
    try:
        if spec.kind == "pd_tuning":
            from sila_core.control.pd_tuning import control_error

            assert spec.pd_tuning is not None
            _, result = control_error(row["kp"], row["kd"], spec.pd_tuning.motion_seed, spec.pd_tuning.steps)
        elif row.get("algo") == RETARGETING:
            from sila_core.evaluation import evaluate_retargeting

            assert spec.grid is not None
            result = evaluate_retargeting(trial_motion(row["motion"], spec, ctx), spec.grid.eval_steps)
        else:
            in_worker_setup(uses_torch=True)
            from sila_core.learning import evaluate_policy

            if model is None:
                raise ConfigError(f"trial {row['trial_id']}: no model to record")
            model_file = staging / "model.zip"
            model_file.write_bytes(model)
            result = evaluate_policy(model_file, trial_motion(row["motion"], spec, ctx))
            model_file.unlink()
        write_recording(result, staging / recording_path(row["trial_id"]), meta)
        return _collect_artifacts(staging)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def train_configs(spec: SweepSpec) -> dict[str, dict[str, Any]]:
    """Build every TrainConfig the sweep will use once, at load, so a bad key fails before Ray starts.

    Returns them as `to_dict()` without the seed, keyed by where they come from (`grid.train.ppo`,
    `hyperparameter.train` without its searched keys): what a resumed sweep must still resolve to."""
    if spec.kind == "pd_tuning":
        return {}
    from orchestrator.backends.optuna import distribution

    out: dict[str, dict[str, Any]] = {}

    def build(where: str, algo: str, tspec: TrainSpec, algo_params: dict[str, Any]) -> None:
        try:
            config = trial_config(spec, algo, tspec, 0, algo_params).to_dict()
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        config.pop("seed")
        config["algo_params"] = {k: v for k, v in config["algo_params"].items() if k not in algo_params}
        out[where] = json.loads(json.dumps(config))  # as train_configs.json will read back

    if spec.kind == "hyperparameter":
        hp = spec.hyperparameter
        assert hp is not None
        first = {}
        for name, rng in hp.space.items():
            dist = distribution(name, rng)
            first[name] = dist.choices[0] if hasattr(dist, "choices") else dist.low  # type: ignore[attr-defined]
        build("hyperparameter.train", hp.algo, hp.train, first)
    else:
        grid = spec.grid
        assert grid is not None
        for algo in grid.algos:
            build(f"grid.train.{algo}", algo, grid.train_for(algo), {})
    return out
