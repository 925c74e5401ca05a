"""Where trials come from: an Optuna study (PD sub-sweeps, hyperparameter search) or a grid.

The scheduler (orchestrator.sweep) only sees this interface: `issue` a request while there is
room, `finish` it with its row's status, `interrupt` it on Ctrl-C, `prune?` for intermediate values.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any, Protocol

from optuna.distributions import FloatDistribution

from orchestrator.backends.optuna import OptunaStudy, distribution
from orchestrator.results import ResultStore
from orchestrator.spec import SweepSpec
from orchestrator.trials import RETARGETING, TrialRequest, trial_config
from sila_core.errors import ConfigError


class Source(Protocol):
    name: str
    direction: str  # minimize | maximize
    total: int

    def issue(self) -> TrialRequest | None: ...
    def finish(self, request: TrialRequest, status: str, objective: float | None) -> None: ...
    def interrupt(self, request: TrialRequest) -> None: ...
    def should_prune(self, request: TrialRequest, step: int, value: float) -> bool: ...


class OptunaSource:
    def __init__(
        self, study: OptunaStudy, name: str, direction: str, total: int, store: ResultStore, fixed: dict[str, Any]
    ) -> None:
        self.study, self.name, self.direction, self.total = study, name, direction, total
        self.store = store
        self.fixed = fixed  # parameters every trial of this study carries (gain_bound)
        recorded = {r["trial_id"]: r for r in store.trials if r["study"] == name}
        # The study is the sampler's memory: a row it never issued means the two files are from
        # different sweeps (or study.db was replaced), and the sampler would propose blind.
        unknown = sorted(set(recorded) - study.recorded_ids())
        if unknown:
            raise ConfigError(
                f"{store.trials_path}: {len(unknown)} trial(s) of study {name} (first {unknown[0]}) are not in "
                f"{study.study.study_name!r} of study.db, expected the study that issued them; remove the sweep "
                "folder to start over"
            )
        self.requeued = study.recover(recorded)
        self._in_flight: dict[str, Any] = {}

    def done(self) -> int:
        return sum(1 for r in self.store.trials if r["study"] == self.name)

    def issue(self) -> TrialRequest | None:
        if self.done() + len(self._in_flight) >= self.total:
            return None
        asked = self.study.ask()
        while asked.trial_id in self.store.done_ids:  # a stale re-run of a recorded trial: drop it
            self.study.tell_failed(asked.number)
            asked = self.study.ask()
        self._in_flight[asked.trial_id] = asked
        return TrialRequest(self.name, asked.trial_id, asked.index, {**asked.params, **self.fixed}, asked.number)

    def finish(self, request: TrialRequest, status: str, objective: float | None) -> None:
        asked = self._in_flight.pop(request.trial_id)
        if status == "complete" and objective is not None:
            self.study.tell_complete(asked.number, objective)
        elif status == "pruned":
            self.study.tell_pruned(asked.number)
        else:
            self.study.tell_failed(asked.number)

    def interrupt(self, request: TrialRequest) -> None:
        asked = self._in_flight.pop(request.trial_id, None)
        if asked is not None:
            self.study.requeue(asked.number, asked)

    def should_prune(self, request: TrialRequest, step: int, value: float) -> bool:
        asked = self._in_flight.get(request.trial_id)
        return asked is not None and self.study.report(asked.number, step, value)


class GridSource:
    """Every letter x algorithm x seed, plus one retargeting row per letter; no sampler."""

    direction = "maximize"

    def __init__(self, spec: SweepSpec, store: ResultStore) -> None:
        grid = spec.grid
        assert grid is not None
        self.name = "grid"
        cells: list[dict[str, Any]] = []
        for letter in grid.letters:
            if grid.retargeting:
                cells.append({"letter": letter, "algo": RETARGETING, "seed": 0})
            for algo, seed in itertools.product(grid.algos, grid.seeds):
                cells.append({"letter": letter, "algo": algo, "seed": seed})
        self.cells = cells
        self.total = len(cells)
        self.store = store
        self._issued: set[str] = set()

    @staticmethod
    def cell_id(cell: dict[str, Any]) -> str:
        if cell["algo"] == RETARGETING:
            return f"{cell['letter']}-{RETARGETING}"
        return f"{cell['letter']}-{cell['algo']}-s{cell['seed']}"

    def issue(self) -> TrialRequest | None:
        done = self.store.done_ids
        for index, cell in enumerate(self.cells):
            tid = self.cell_id(cell)
            if tid not in done and tid not in self._issued:
                self._issued.add(tid)
                return TrialRequest(self.name, tid, index, dict(cell))
        return None

    def finish(self, request: TrialRequest, status: str, objective: float | None) -> None:
        self._issued.discard(request.trial_id)

    def interrupt(self, request: TrialRequest) -> None:
        self._issued.discard(request.trial_id)

    def should_prune(self, request: TrialRequest, step: int, value: float) -> bool:
        return False


def pd_study_name(bound: float) -> str:
    return f"bound-{bound:g}"


def build_sources(spec: SweepSpec, store: ResultStore, db_path: Path) -> list[Source]:
    if spec.kind == "pd_tuning":
        pd = spec.pd_tuning
        assert pd is not None
        out: list[Source] = []
        for i, bound in enumerate(pd.bounds):
            dists = {"kp": FloatDistribution(0.0, bound), "kd": FloatDistribution(0.0, bound)}
            study = OptunaStudy(db_path, f"{spec.name}/{pd_study_name(bound)}", "minimize", dists, spec.seed + i,
                                f"b{bound:g}")
            out.append(OptunaSource(study, pd_study_name(bound), "minimize", pd.trials_per_bound, store,
                                    {"gain_bound": bound}))
        return out
    if spec.kind == "hyperparameter":
        hp = spec.hyperparameter
        assert hp is not None
        dists = {name: distribution(name, rng) for name, rng in hp.space.items()}
        eval_every = trial_config(spec, hp.algo, hp.train, 0, {}).eval_every  # the unit of the reported steps
        study = OptunaStudy(db_path, f"{spec.name}/{hp.algo}", "maximize", dists, spec.seed, "hp", hp.pruner,
                            eval_every=eval_every)
        return [OptunaSource(study, "hyperparameter", "maximize", hp.trials, store, {})]
    return [GridSource(spec, store)]
