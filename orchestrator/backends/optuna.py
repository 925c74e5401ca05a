"""Everything SiLa asks of Optuna, behind one module: TPE ask/tell over a SQLite study.

Why ask/tell over plain Ray tasks rather than Ray Tune's OptunaSearch:
- The driver is the only process that touches the study, so a SQLite file is safe (one writer)
  and `optuna-dashboard sqlite:///artifacts/<sweep>/study.db` shows the live study.
- Resume is ours to define: trials.parquet is the record of finished trials and the study is
  reconciled with it on start (see `OptunaStudy.recover`). Tune would add its own experiment
  state and restore logic beside ours, and two sources of truth disagree after a SIGKILL.
- Failures map one to one: a NaN objective is told as FAIL, not as a number; a pruned trial as PRUNED.
- Pruning needs intermediate values while a trial runs. Trials post them to a Ray actor mailbox
  (orchestrator.backends.ray.Mailbox); the driver reports them here and answers prune/continue.
  Reporting only after a trial finished would make pruning save nothing.

TPE runs with `constant_liar=True`, so trials asked while others are still running are pushed
away from the running ones instead of all landing on the same point.

Resume is deterministic: the sampler is re-seeded before every ask from (spec seed, trial index),
so what it proposes for trial index k depends only on the trials the study holds, never on how
many asks an earlier process made. One sampler seeded once per process would, on resume, replay
its random start-up draws from the beginning and propose points already tried.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import sqlalchemy.exc
from optuna.distributions import BaseDistribution, CategoricalDistribution, FloatDistribution, IntDistribution
from optuna.trial import TrialState

from orchestrator.spec import HP_PARAMS, ParamRange, PrunerSpec
from sila_core.errors import ConfigError

optuna.logging.set_verbosity(optuna.logging.WARNING)  # one INFO line per trial would garble the display

TRIAL_ID_ATTR = "sila_trial_id"
INDEX_ATTR = "sila_index"
TPE_STARTUP_TRIALS = 10  # Optuna's default: random draws before TPE models the results
# Asks in a row that may return points already completed before one is trained anyway (a small
# space can be used up).
MAX_REPEATED_ASKS = 20


def sampler_seed(seed: int, index: int) -> int:
    """The sampler's seed for the trial at `index`: independent streams per index, same seed same draws."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def storage_url(path: Path) -> str:
    return f"sqlite:///{path.resolve()}"


def open_storage(path: Path) -> optuna.storages.RDBStorage:
    """The study's SQLite storage, in WAL mode with synchronous=NORMAL.

    Why: the driver asks and tells once per trial and each is several commits; with SQLite's
    default rollback journal and a full fsync per commit an `ask` took ~170 ms on a busy 2-core
    machine (~45 ms in WAL), serial time in which a worker waits for its next trial. WAL with
    synchronous=NORMAL survives a killed process (what resume is about); only an OS crash can lose
    the last commits, and trials.parquet, not the study, is the record of finished trials.
    """
    from sqlalchemy import event

    storage = optuna.storages.RDBStorage(storage_url(path))

    def on_connect(dbapi_conn: Any, _record: Any) -> None:
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    event.listen(storage.engine, "connect", on_connect)
    storage.engine.dispose()  # connections opened before the listener lack the pragmas
    return storage


def check_storage(path: Path) -> None:
    """Read-only: raise ConfigError unless `path` (if it exists) is an SQLite file holding Optuna's
    tables. Run before Ray starts, so a damaged study fails in a second instead of after it."""
    import sqlite3

    if not path.is_file() or path.stat().st_size == 0:
        return  # none yet (or killed as SQLite made it): Optuna creates the tables
    try:
        con = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
        try:
            con.execute("SELECT count(*) FROM studies").fetchone()
        finally:
            con.close()
    except sqlite3.Error as exc:
        raise ConfigError(f"{path}: not a readable Optuna study ({type(exc).__name__}), expected the sweep's SQLite "
                          "study; remove the sweep folder to start over") from None


def distribution(name: str, rng: ParamRange) -> BaseDistribution:
    integer = rng.integer or HP_PARAMS.get(name) is int
    if rng.choices is not None:
        values = tuple(int(v) for v in rng.choices) if integer else tuple(float(v) for v in rng.choices)
        return CategoricalDistribution(values)
    assert rng.low is not None and rng.high is not None
    if integer:
        return IntDistribution(int(rng.low), int(rng.high), log=rng.log)
    return FloatDistribution(rng.low, rng.high, log=rng.log)


def make_pruner(spec: PrunerSpec | None, eval_every: int = 1) -> optuna.pruners.BasePruner:
    """Trials report at env steps; `eval_every` turns successive halving's evaluations into them."""
    if spec is None or spec.kind == "none":
        return optuna.pruners.NopPruner()
    if spec.kind == "median":
        return optuna.pruners.MedianPruner(n_startup_trials=spec.n_startup_trials, n_warmup_steps=spec.n_warmup_steps)
    # Optuna's rungs are min_resource * reduction_factor**k in the reported step's unit.
    return optuna.pruners.SuccessiveHalvingPruner(
        min_resource=spec.min_resource * eval_every, reduction_factor=spec.reduction_factor
    )


@dataclass(frozen=True)
class Asked:
    number: int
    trial_id: str
    index: int
    params: dict[str, Any]


class OptunaStudy:
    """One Optuna study (a PD sub-sweep, or the hyperparameter search) in the sweep's study.db."""

    def __init__(
        self,
        db_path: Path,
        study_name: str,
        direction: str,
        distributions: dict[str, BaseDistribution],
        seed: int,
        id_prefix: str,
        pruner: PrunerSpec | None = None,
        n_startup_trials: int = TPE_STARTUP_TRIALS,
        eval_every: int = 1,
    ) -> None:
        self.seed, self.n_startup_trials = seed, n_startup_trials
        try:
            self.study = optuna.create_study(
                storage=open_storage(db_path),
                study_name=study_name,
                direction=direction,
                sampler=self._sampler(0),
                pruner=make_pruner(pruner, eval_every),
                load_if_exists=True,
            )
            trials = self.study.get_trials(deepcopy=False)
        except sqlalchemy.exc.SQLAlchemyError as exc:
            kind = type(getattr(exc, "orig", None) or exc).__name__
            raise ConfigError(f"{db_path}: not a readable Optuna study ({kind}), expected the sweep's SQLite study; "
                              "remove the sweep folder to start over") from None
        except ValueError as exc:  # e.g. the study exists with the other direction
            raise ConfigError(f"{db_path}: study {study_name!r} does not fit this spec ({_short(exc)})") from None
        self.distributions = distributions
        self.id_prefix = id_prefix
        self._live: dict[int, optuna.Trial] = {}
        # Trial indices are contiguous: a re-run keeps its index, a fresh ask takes the next one.
        self._next_index = 1 + max((int(t.user_attrs[INDEX_ATTR]) for t in trials if INDEX_ATTR in t.user_attrs),
                                   default=-1)

    def _sampler(self, index: int) -> optuna.samplers.TPESampler:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return optuna.samplers.TPESampler(seed=sampler_seed(self.seed, index), constant_liar=True,
                                              n_startup_trials=self.n_startup_trials)

    def recorded_ids(self) -> set[str]:
        """The ids of the trials this study has issued (every state): what trials.parquet may hold."""
        return {str(t.user_attrs[TRIAL_ID_ATTR]) for t in self.study.get_trials(deepcopy=False)
                if TRIAL_ID_ATTR in t.user_attrs}

    def trial_id(self, index: int) -> str:
        return f"{self.id_prefix}-{index:04d}"

    def recover(self, recorded: dict[str, dict[str, Any]]) -> list[str]:
        """Reconcile trials a killed run left RUNNING with trials.parquet (`recorded`: id -> row).

        Recorded trials are told their recorded outcome (the kill came between the Parquet write
        and the tell). Unrecorded ones are enqueued again with the same parameters, id and index
        (unless a re-run is already waiting: a kill between enqueue and tell), then told FAIL, so
        the next asks re-run exactly them. A trial killed inside `ask` (no index yet) was never
        issued: it is failed, and the next ask proposes its point again under that index.
        Returns the re-enqueued ids.
        """
        trials = self.study.get_trials(deepcopy=False)
        waiting = {int(t.user_attrs[INDEX_ATTR]) for t in trials
                   if t.state == TrialState.WAITING and INDEX_ATTR in t.user_attrs}
        requeued = []
        for t in trials:
            if t.state != TrialState.RUNNING:
                continue
            if INDEX_ATTR not in t.user_attrs:
                self.study.tell(t.number, state=TrialState.FAIL, skip_if_finished=True)
                continue
            index = int(t.user_attrs[INDEX_ATTR])
            tid = self.trial_id(index)
            row = recorded.get(tid)
            if row is not None:
                self._tell_row(t.number, row)
                continue
            if index not in waiting and set(t.params) == set(self.distributions):
                self.study.enqueue_trial(dict(t.params), user_attrs={TRIAL_ID_ATTR: tid, INDEX_ATTR: index})
                waiting.add(index)
            self.study.tell(t.number, state=TrialState.FAIL, skip_if_finished=True)
            requeued.append(tid)
        return requeued

    def _tell_row(self, number: int, row: dict[str, Any]) -> None:
        if row["status"] == "complete" and row["objective"] is not None:
            self.study.tell(number, row["objective"], skip_if_finished=True)
        elif row["status"] == "pruned":
            self.study.tell(number, state=TrialState.PRUNED, skip_if_finished=True)
        else:
            self.study.tell(number, state=TrialState.FAIL, skip_if_finished=True)

    def _completed_value(self, params: dict[str, Any]) -> float | None:
        """The objective of an issued trial with exactly these parameters that completed, if any."""
        for t in self.study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
            if TRIAL_ID_ATTR in t.user_attrs and t.params == params:
                return float(t.value)  # type: ignore[arg-type]
        return None

    def ask(self) -> Asked:
        index = self._next_index
        self.study.sampler = self._sampler(index)
        for attempt in range(MAX_REPEATED_ASKS):
            trial = self.study.ask(self.distributions)
            value = None if INDEX_ATTR in trial.user_attrs else self._completed_value(trial.params)
            if value is None or attempt == MAX_REPEATED_ASKS - 1:
                break
            # TPE re-proposes points of a categorical space. A trial's seeds are fixed, so a point
            # trained to completion gives the same objective again: tell TPE that value (as a trial
            # of no id, which trials.parquet does not list) and ask again instead of training it.
            self.study.tell(trial.number, value)
        if INDEX_ATTR in trial.user_attrs:  # an enqueued re-run keeps its index and id
            index = int(trial.user_attrs[INDEX_ATTR])
            tid = str(trial.user_attrs.get(TRIAL_ID_ATTR, self.trial_id(index)))
        else:
            tid = self.trial_id(index)
            # The index first: recover treats a trial without one as never issued.
            trial.set_user_attr(INDEX_ATTR, index)
            trial.set_user_attr(TRIAL_ID_ATTR, tid)
            self._next_index = index + 1
        self._live[trial.number] = trial
        return Asked(trial.number, tid, index, dict(trial.params))

    def report(self, number: int, step: int, value: float) -> bool:
        """Report an intermediate value; True when the pruner says stop."""
        trial = self._live.get(number)
        if trial is None or not math.isfinite(value):
            return False
        trial.report(value, step)
        return bool(trial.should_prune())

    def tell_complete(self, number: int, value: float) -> None:
        self._live.pop(number, None)
        self.study.tell(number, value, skip_if_finished=True)

    def tell_failed(self, number: int) -> None:
        """Failures, NaN objectives included: told as FAIL, never as numbers."""
        self._live.pop(number, None)
        self.study.tell(number, state=TrialState.FAIL, skip_if_finished=True)

    def tell_pruned(self, number: int) -> None:
        self._live.pop(number, None)
        self.study.tell(number, state=TrialState.PRUNED, skip_if_finished=True)

    def requeue(self, number: int, asked: Asked) -> None:
        """A trial cancelled by Ctrl-C: run it again on resume, same id and params, and fail this one.

        Enqueued before the tell: a kill in between leaves it RUNNING with its re-run waiting,
        which recover recognises; the other order could lose the trial."""
        self.study.enqueue_trial(asked.params, user_attrs={TRIAL_ID_ATTR: asked.trial_id, INDEX_ATTR: asked.index})
        self.tell_failed(number)


def _short(exc: BaseException, limit: int = 120) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."
