"""Sweep specs: frozen dataclasses loaded from YAML and validated at load.

One format for the three kinds; the section named after `kind` holds what is specific to it:

    name: pd-quick          # the artifacts folder: artifacts/<name>/
    kind: pd_tuning         # pd_tuning | hyperparameter | grid
    seed: 0                 # the sampler's seed (Optuna TPE)
    execution: {num_cpus_per_trial: 1, max_concurrent: 2}
    pd_tuning: {bounds: [100, 10, 1], trials_per_bound: 8, steps: 500}

Motions are named as `shipped:A` (a motion shipped in sila_core/motions), `random:SEED`
(sila_core.motion.random_motion) or a file path, relative to the spec file's folder.
Every error names the key path and what was expected. Nothing in a spec is evaluated.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import yaml

from orchestrator.inputs import GAIN_MAX, SEED_MAX, STEPS_MAX, check_sb3_params, check_sb3_value
from orchestrator.safe_yaml import load_file, shown
from orchestrator.typed_config import build, to_plain
from sila_core.errors import ConfigError
from sila_core.model.hands import check_hand_model

Kind = Literal["pd_tuning", "hyperparameter", "grid"]
Algo = Literal["ppo", "sac"]
RecordingMode = Literal["none", "best", "all"]
KINDS: tuple[str, ...] = ("pd_tuning", "hyperparameter", "grid")
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")

# The SB3 keyword arguments a hyperparameter search may vary. Each is one typed column of
# trials.parquet (orchestrator.results), which is why the list is closed.
HP_PARAMS: dict[str, type] = {
    "learning_rate": float,
    "n_steps": int,
    "batch_size": int,
    "gamma": float,
    "n_epochs": int,
    "log_std_init": float,
    "weight_decay": float,
    "gae_lambda": float,
    "clip_range": float,
    "ent_coef": float,
    "tau": float,
    "train_freq": int,
    "gradient_steps": int,
    "learning_starts": int,
    "buffer_size": int,
}


@dataclass(frozen=True)
class Execution:
    num_cpus_per_trial: float = field(default=1.0, metadata={"gt": 0, "max": 1024})
    # Trials in flight at once. None: the cluster's CPUs // num_cpus_per_trial when the sweep starts.
    max_concurrent: int | None = field(default=None, metadata={"min": 1, "max": 10_000})


@dataclass(frozen=True)
class FailureInjection:
    """FOR TESTING ONLY: make the trial issued at `trial_index` (0-based, in issue order) fail."""

    trial_index: int = field(default=0, metadata={"min": 0, "max": 1_000_000})
    mode: Literal["raise", "nan", "exit"] = "raise"  # exit: the worker process dies (os._exit)


@dataclass(frozen=True)
class Testing:
    inject_failure: FailureInjection | None = None
    # Seconds each trial sleeps before it starts, so that tests can kill a sweep mid-trial.
    trial_delay_s: float = field(default=0.0, metadata={"min": 0, "max": 60})


@dataclass(frozen=True)
class PDTuningSpec:
    """The paper's controller tuning: kp, kd ~ U[0, bound] for each bound, minimise eps_control."""

    bounds: tuple[float, ...] = field(default=(100.0, 10.0, 1.0), metadata={"gt": 0, "max": GAIN_MAX, "nonempty": True})
    trials_per_bound: int = field(default=100, metadata={"min": 1, "max": 100_000})
    motion_seed: int = field(default=0, metadata={"min": 0, "max": SEED_MAX})
    steps: int = field(default=2000, metadata={"min": 1, "max": 100_000})

    def __post_init__(self) -> None:
        if len(set(self.bounds)) != len(self.bounds):
            raise ConfigError(f"bounds: {list(self.bounds)}, expected distinct upper bounds")


@dataclass(frozen=True)
class ParamRange:
    """A search dimension: `choices: [...]`, or `low`/`high` (with `log`, `integer`)."""

    choices: tuple[float, ...] | None = field(default=None, metadata={"nonempty": True})
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False

    def __post_init__(self) -> None:
        if self.choices is not None:
            if self.low is not None or self.high is not None:
                raise ConfigError("give either choices or low/high, not both")
            return
        if self.low is None or self.high is None:
            raise ConfigError("expected choices: [...] or both low and high")
        if not self.low < self.high:
            raise ConfigError(f"low {self.low} >= high {self.high}, expected low < high")
        if self.log and self.low <= 0:
            raise ConfigError(f"low {self.low} with log: true, expected low > 0")


@dataclass(frozen=True)
class PrunerSpec:
    kind: Literal["none", "median", "successive_halving"] = "median"
    n_startup_trials: int = field(default=5, metadata={"min": 0, "max": 100_000})  # median: trials before pruning starts
    n_warmup_steps: int = field(default=0, metadata={"min": 0, "max": STEPS_MAX})  # median: env steps before a trial can be pruned
    min_resource: int = field(default=1, metadata={"min": 1, "max": 100_000})  # successive halving: in evaluations
    reduction_factor: int = field(default=3, metadata={"min": 2, "max": 100})


@dataclass(frozen=True)
class TrainSpec:
    """What `sila_core.learning.train.TrainConfig.from_preset(algo, preset, **overrides)` receives."""

    preset: str = "fast"
    total_steps: int | None = field(default=None, metadata={"min": 1, "max": STEPS_MAX})
    eval_every: int | None = field(default=None, metadata={"min": 1, "max": STEPS_MAX})
    n_envs: int | None = field(default=None, metadata={"min": 1, "max": 256})
    hidden_sizes: tuple[int, ...] | None = field(default=None, metadata={"min": 1, "max": 65536, "nonempty": True})
    algo_params: dict[str, Any] = field(default_factory=dict)  # fixed SB3 kwargs
    overrides: dict[str, Any] = field(default_factory=dict)  # any other TrainConfig field

    def config_overrides(self, seed: int, algo_params: dict[str, Any] | None = None) -> dict[str, Any]:
        out: dict[str, Any] = dict(self.overrides)
        for key in ("total_steps", "eval_every", "n_envs"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.hidden_sizes is not None:
            out["hidden_sizes"] = tuple(self.hidden_sizes)
        out["algo_params"] = {**self.algo_params, **(algo_params or {})}
        out["seed"] = seed
        return out


@dataclass(frozen=True)
class HyperparameterSpec:
    algo: Algo = "ppo"
    motion: str = "shipped:A"
    trials: int = field(default=100, metadata={"min": 1, "max": 100_000})
    seeds: tuple[int, ...] = field(default=(0,), metadata={"min": 0, "max": SEED_MAX, "nonempty": True})  # objective: mean over seeds
    train: TrainSpec = field(default_factory=TrainSpec)
    space: dict[str, ParamRange] = field(default_factory=dict, metadata={"nonempty": True})
    pruner: PrunerSpec = field(default_factory=PrunerSpec)

    def __post_init__(self) -> None:
        for name, rng in self.space.items():
            if name not in HP_PARAMS:
                raise ConfigError(f"space.{name}: unknown parameter, expected one of {', '.join(HP_PARAMS)}")
            if HP_PARAMS[name] is int:
                vals = rng.choices if rng.choices is not None else (rng.low, rng.high)
                if any(float(v) != int(v) for v in vals):  # type: ignore[arg-type]
                    raise ConfigError(f"space.{name}: {list(vals)}, expected integers")
            if name in self.train.algo_params:
                raise ConfigError(f"space.{name}: also fixed in train.algo_params, expected one or the other")
            if rng.choices is not None:
                for i, v in enumerate(rng.choices):
                    check_sb3_value(name, int(v) if HP_PARAMS[name] is int else v, f"space.{name}.choices[{i}]", self.algo)
            else:
                for end in ("low", "high"):
                    v = getattr(rng, end)
                    check_sb3_value(name, int(v) if HP_PARAMS[name] is int else v, f"space.{name}.{end}", self.algo)
        check_sb3_params(self.train.algo_params, "train.algo_params", self.algo)
        if len(set(self.seeds)) != len(self.seeds):
            raise ConfigError(f"seeds: {list(self.seeds)}, expected distinct seeds")


@dataclass(frozen=True)
class GridSpec:
    """Every letter x seed x algorithm with fixed hyperparameters (the paper's Table II)."""

    letters: tuple[str, ...] = field(default=("A", "B", "C", "D", "E", "F"), metadata={"nonempty": True})
    # "shipped": sila_core/motion/shipped/<L>.parquet; otherwise a folder holding <L>.parquet, <L>.txt or <L>.json.
    motions: str = "shipped"
    seeds: tuple[int, ...] = field(default=tuple(range(10)), metadata={"min": 0, "max": SEED_MAX, "nonempty": True})
    algos: tuple[Algo, ...] = field(default=("ppo", "sac"), metadata={"nonempty": True})
    train: dict[str, TrainSpec] = field(default_factory=dict)  # per algorithm
    retargeting: bool = True  # also score retargeting per letter (Table II's first column)
    eval_steps: int = field(default=2000, metadata={"min": 1, "max": 100_000})

    def __post_init__(self) -> None:
        for algo, tspec in self.train.items():
            if algo not in ("ppo", "sac"):
                raise ConfigError(f"train.{algo}: unknown algorithm, expected ppo or sac")
            check_sb3_params(tspec.algo_params, f"train.{algo}.algo_params", algo)
            if "eval_steps" in tspec.overrides:
                raise ConfigError(f"train.{algo}.overrides.eval_steps: set grid.eval_steps instead, so that "
                                  "retargeting and policies are scored over the same steps")
        for i, letter in enumerate(self.letters):
            if not re.fullmatch(r"[A-Za-z0-9_-]+", letter):
                raise ConfigError(f"letters[{i}]: {shown(letter)}, expected a letter or motion name")
        for name, vals in (("letters", self.letters), ("seeds", self.seeds), ("algos", self.algos)):
            if len(set(vals)) != len(vals):
                raise ConfigError(f"{name}: {list(vals)}, expected distinct values")

    def train_for(self, algo: str) -> TrainSpec:
        return self.train.get(algo, TrainSpec())


@dataclass(frozen=True)
class SweepSpec:
    name: str
    kind: Kind
    seed: int = field(default=0, metadata={"min": 0, "max": SEED_MAX})
    description: str = ""
    execution: Execution = field(default_factory=Execution)
    recordings: RecordingMode = "best"
    pd_tuning: PDTuningSpec | None = None
    hyperparameter: HyperparameterSpec | None = None
    grid: GridSpec | None = None
    testing: Testing = field(default_factory=Testing)
    # The hand every trial simulates (sila_core.model.hands); its motions must be that hand's.
    hand_model: str = "paper15"
    base_dir: str = ""  # the spec file's folder, for relative motion paths (set by load_spec)

    def __post_init__(self) -> None:
        check_hand_model(self.hand_model)
        if not NAME_RE.match(self.name) or len(self.name) > 100:
            raise ConfigError(f"name: {shown(self.name)}, expected letters, digits, '_', '-' or '.' (a folder name of at most 100 characters)")
        if getattr(self, self.kind) is None:
            raise ConfigError(f"{self.kind}: missing, expected a {self.kind} section for kind {self.kind}")
        for kind in KINDS:
            if kind != self.kind and getattr(self, kind) is not None:
                raise ConfigError(f"{kind}: given, but kind is {self.kind}; expected only a {self.kind} section")

    @property
    def section(self) -> PDTuningSpec | HyperparameterSpec | GridSpec:
        return getattr(self, self.kind)

    def to_dict(self) -> dict[str, Any]:
        return to_plain(self)


def parse_spec(data: Any, base_dir: str | Path = ".") -> SweepSpec:
    if not isinstance(data, dict):
        raise ConfigError(f"spec: {type(data).__name__}, expected a mapping with name and kind")
    data = dict(data)
    data.pop("base_dir", None)
    spec = build(SweepSpec, data, "")
    return replace(spec, base_dir=str(Path(base_dir).resolve()))


def load_spec(path: str | Path) -> SweepSpec:
    path = Path(path)
    if not path.is_file():
        what = "is a folder" if path.is_dir() else "no such spec file"
        raise ConfigError(f"{path}: {what}, expected a YAML sweep spec")
    data = load_file(path)  # bounded, strict SafeLoader: no tags that construct objects, no alias bombs
    try:
        return parse_spec(data, path.parent)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def dump_spec(spec: SweepSpec) -> str:
    return yaml.safe_dump(spec.to_dict(), sort_keys=False)
