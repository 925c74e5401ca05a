"""The sweep driver: issue trials from the sources to Ray, record each result, resume, stop cleanly.

Reliability, in order of what can go wrong:
- a trial raises, returns NaN, or its worker dies: its row is written with status failed and the
  error, Optuna is told FAIL, and the sweep goes on;
- the driver is SIGKILLed: finished trials are in trials.parquet (rewritten atomically after each
  one); running ones are not, so the next run of the same command re-issues exactly those
  (Optuna trials left RUNNING are failed and re-enqueued with the same id and parameters);
- Ctrl-C (or SIGTERM): running trials are re-enqueued and stopped, finished rows stay, and
  `SweepInterrupted` tells the command to exit non-zero.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from orchestrator.backends import ray as ray_backend
from orchestrator.backends.optuna import check_storage
from orchestrator.progress import StudyProgress, SweepProgress
from orchestrator.provenance import check_folder, check_train_configs, git_commit, prepare_folder
from orchestrator.results import TRIALS_SCHEMA, ResultStore, TrialRecord, check_sweep_tables, utc_now
from orchestrator.sources import Source, build_sources
from orchestrator.spec import SweepSpec
from orchestrator.trials import (
    RETARGETING,
    TrialContext,
    TrialRequest,
    record_best,
    run_trial,
    sweep_motions,
    train_configs,
    write_artifacts,
)
from sila_core.errors import ConfigError, SiLaError
from sila_core.util.io import check_output_folder, remove_created
from sila_core.util.lock import claim_folder

STUDY_DB = "study.db"


class SweepInterrupted(Exception):
    def __init__(self, cancelled: int, finished: int, folder: Path) -> None:
        super().__init__(
            f"interrupted: cancelled {cancelled} running trial(s); {finished} finished trial(s) kept in {folder}; "
            "run the same command again to resume"
        )


@dataclass(frozen=True)
class SweepOptions:
    out_root: Path = Path("artifacts")
    address: str | None = None  # None: embedded local Ray
    recordings: str | None = None  # none | best | all; None: the spec's
    quiet: bool = False
    max_concurrent: int | None = None  # overrides the spec (benchmarks)
    poll_s: float = 0.2


@dataclass(frozen=True)
class SweepSummary:
    folder: Path
    total: int
    recorded: int
    complete: int
    failed: int
    pruned: int
    ran_now: int  # trials finished by this invocation
    wall_seconds: float
    concurrency: int
    resumed: bool
    best: dict[str, tuple[str, float]] = field(default_factory=dict)  # study -> (trial id, objective)
    warnings: tuple[str, ...] = ()

    def line(self) -> str:
        best = "; ".join(f"{s}: {t} {v:.5g}" for s, (t, v) in self.best.items())
        return (
            f"sweep {self.folder.name}: {self.recorded}/{self.total} trials recorded ({self.complete} complete, "
            f"{self.failed} failed, {self.pruned} pruned), {self.ran_now} run now in {self.wall_seconds:.1f} s "
            f"with {self.concurrency} in flight{'; resumed' if self.resumed else ''}. best: {best or '--'}"
        )


def _param_columns(request: TrialRequest) -> dict[str, Any]:
    names = set(TRIALS_SCHEMA.names)
    cols = {k: v for k, v in request.params.items() if k in names}
    if cols.get("algo") == RETARGETING:
        cols.pop("seed", None)
    return cols


def _best_rows(spec: SweepSpec, rows: list[dict[str, Any]], direction: dict[str, str]) -> list[dict[str, Any]]:
    """The trials whose evaluation --recordings best keeps: per PD sub-sweep, per search, per grid cell."""
    groups: dict[Any, list[dict[str, Any]]] = {}
    for r in rows:
        if r["status"] != "complete" or r["objective"] is None:
            continue
        key = (r["letter"], r["algo"]) if spec.kind == "grid" else r["study"]
        groups.setdefault(key, []).append(r)
    out = []
    for group in groups.values():
        study = group[0]["study"]
        pick = min if direction.get(study) == "minimize" else max
        out.append(pick(group, key=lambda r: r["objective"]))
    return out


class _Scheduler:
    def __init__(self, spec: SweepSpec, sources: list[Source], store: ResultStore, ctx: TrialContext,
                 concurrency: int, progress: SweepProgress, commit: str | None, poll_s: float,
                 cluster: ray_backend.Cluster) -> None:
        self.spec, self.sources, self.store, self.ctx, self.cluster = spec, sources, store, ctx, cluster
        self.concurrency, self.progress, self.commit, self.poll_s = concurrency, progress, commit, poll_s
        self.in_flight: dict[Any, tuple[Source, TrialRequest]] = {}
        self.by_trial: dict[str, tuple[Source, TrialRequest]] = {}
        self.ran = 0

    def _fill(self) -> None:
        while len(self.in_flight) < self.concurrency:
            for src in self.sources:
                req = src.issue()
                if req is not None:
                    break
            else:
                return
            handle = ray_backend.submit(run_trial, (self.spec, req, self.ctx), self.spec.execution.num_cpus_per_trial)
            self.in_flight[handle] = (src, req)
            self.by_trial[req.trial_id] = (src, req)

    def _collect(self, handle: Any, submitted: dict[Any, Any]) -> tuple[Source, TrialRequest, Any, Any]:
        src, req = self.in_flight.pop(handle)
        self.by_trial.pop(req.trial_id, None)
        return src, req, ray_backend.outcome(handle), submitted.pop(handle)

    def _record(self, src: Source, req: TrialRequest, res: Any, started: Any) -> None:
        values: dict[str, Any] = {**_param_columns(req), "optuna_number": req.optuna_number, "git_commit": self.commit}
        objective: float | None = None
        curve: list[dict[str, Any]] = []
        ended = utc_now()
        if res.error is None:
            try:  # the trial's files, carried back from its worker, into the sweep folder
                write_artifacts(self.store.folder, res.value.artifacts, res.value.values)
            except (OSError, SiLaError) as exc:
                res = ray_backend.TaskOutcome(error=f"writing its files failed: {type(exc).__name__}: {exc}")
        if res.error is not None:
            status, values["error"] = "failed", res.error
        else:
            out = res.value
            values.update(out.values)
            values["host"] = out.host
            started, ended = out.started_at or started, out.ended_at or ended
            curve = [{"sweep": self.spec.name, **row} for row in out.curve]
            if not (isinstance(out.objective, (int, float)) and math.isfinite(out.objective)):
                status, values["error"] = "failed", f"objective is {out.objective!r}, not a finite number"
            else:
                objective = float(out.objective)
                status = "pruned" if out.pruned else "complete"
        values["objective"] = objective
        record = TrialRecord(self.spec.name, self.spec.kind, req.study, req.trial_id, status, started, ended, values)
        self.store.add(record, curve)  # Parquet first: it is the record resume trusts
        src.finish(req, status, objective)
        self.progress.record(req.study, status, objective, req.trial_id)
        self.ran += 1

    def _pruning(self) -> None:
        mailbox = self.ctx.mailbox
        if mailbox is None:
            return
        for trial_id, step, value in mailbox.drain():
            entry = self.by_trial.get(trial_id)
            prune = entry is not None and entry[0].should_prune(entry[1], step, value)
            mailbox.decide(trial_id, step, prune)

    def run(self) -> None:
        submitted: dict[Any, Any] = {}
        # Ctrl-C (and SIGTERM) only set a flag here, which the loop checks between polls: a
        # KeyboardInterrupt raised by the default handler can land inside a garbage-collector
        # callback (SQLAlchemy's, for one), where Python prints it and carries on.
        signals: list[int] = []
        previous = _catch_signals(signals)
        try:
            while True:
                if signals:
                    raise KeyboardInterrupt
                self._fill()
                for h in self.in_flight:
                    submitted.setdefault(h, utc_now())
                if not self.in_flight:
                    self.progress.set_running({})
                    return
                running: dict[str, int] = {}
                for _, req in self.in_flight.values():
                    running[req.study] = running.get(req.study, 0) + 1
                self.progress.set_running(running)
                done = [self._collect(h, submitted) for h in ray_backend.wait(list(self.in_flight), self.poll_s)]
                if done:
                    # Give the free workers their next trials before the bookkeeping (Parquet write,
                    # Optuna tell), so a worker never idles while the driver writes. Safe for resume:
                    # a trial's row is written before it is told, and the new trials are RUNNING.
                    self._fill()
                    for h in self.in_flight:
                        submitted.setdefault(h, utc_now())
                for entry in done:
                    self._record(*entry)
                self._pruning()
        except KeyboardInterrupt:
            cancelled = len(self.in_flight)
            for src, req in self.in_flight.values():  # re-enqueue first: nothing after this can lose a trial
                src.interrupt(req)
            ray_backend.cancel_running(list(self.in_flight), self.cluster)
            self.in_flight.clear()
            raise SweepInterrupted(cancelled, len(self.store.trials), self.store.folder) from None
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def _catch_signals(caught: list[int]) -> dict[int, Any]:
    """SIGINT and SIGTERM append to `caught` until restored; returns the handlers they had."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {signum: signal.signal(signum, lambda n, _frame: caught.append(n)) for signum in (signal.SIGINT, signal.SIGTERM)}


def check_concurrency(spec: SweepSpec, cluster: ray_backend.Cluster) -> None:
    """A trial holds num_cpus_per_trial CPUs on one node; more than any node has would queue forever."""
    need = spec.execution.num_cpus_per_trial
    if need > cluster.node_cpus:
        raise ConfigError(
            f"execution.num_cpus_per_trial: {need:g}, expected at most {cluster.node_cpus:g} (the CPUs of the "
            f"largest of the {cluster.nodes} node(s) of {cluster.address}); a trial runs on one node"
        )


def run_sweep(spec: SweepSpec, options: SweepOptions | None = None) -> SweepSummary:
    """Check everything that can be checked, then write; a sweep that fails before its first trial
    leaves no folder behind (and a resume that fails before its first trial leaves its folder as it was)."""
    opts = options or SweepOptions()
    t0 = time.monotonic()
    configs = train_configs(spec)  # fail on a bad TrainConfig or a missing motion before Ray starts
    motions = sweep_motions(spec)
    folder = Path(opts.out_root) / spec.name
    check_output_folder(folder, "sweep", error=ConfigError)
    if folder.exists() and not folder.is_dir():
        check_folder(spec, folder)  # its one-line refusal
    # A cluster address is joined before the folder is made: Ray's C++ core can end the process
    # there (a stale or silent address), where no cleanup of a half-made folder would run.
    early = ray_backend.connect(opts.address) if opts.address is not None else None
    try:
        lock = claim_folder(folder, "sweep")
        try:
            return _run_locked(spec, opts, folder, lock.created, configs, motions, t0, early)
        finally:
            lock.release()
    finally:
        ray_backend.shutdown(early)


def _run_locked(spec: SweepSpec, opts: SweepOptions, folder: Path, created: Path | None, configs: Any, motions: Any,
                t0: float, cluster: ray_backend.Cluster | None) -> SweepSummary:
    recordings = opts.recordings or spec.recordings
    sched = None
    try:
        resuming = check_folder(spec, folder)
        if resuming:
            check_train_configs(folder, configs)
            check_sweep_tables(folder)
            db = folder / STUDY_DB
            check_storage(db)
            if spec.kind != "grid" and ResultStore(folder).trials and (not db.is_file() or db.stat().st_size == 0):
                raise ConfigError(f"{db}: {'missing' if not db.exists() else 'empty'}, but trials.parquet holds "
                                  "trials; expected the study that issued them (the sampler's memory); remove the "
                                  "sweep folder to start over")
    except BaseException:
        remove_created(created)
        raise
    commit = git_commit()
    try:
        cluster = cluster or ray_backend.connect(opts.address)
    except BaseException:
        remove_created(created)
        raise
    mailbox = None
    warnings: list[str] = []
    try:
        check_concurrency(spec, cluster)
        store = ResultStore(folder)
        sources = build_sources(spec, store, folder / STUDY_DB)
        resumed = prepare_folder(spec, folder, {"address": opts.address or "local", "recordings": recordings},
                                 resuming, configs)
        per_trial = spec.execution.num_cpus_per_trial
        concurrency = opts.max_concurrent or spec.execution.max_concurrent or max(1, int(cluster.cpus // per_trial))
        hp = spec.hyperparameter
        if hp is not None and hp.pruner.kind != "none":
            mailbox = ray_backend.Mailbox()
        ctx = TrialContext(recordings, sources[0].name, mailbox, motions)
        _clean_partial_recordings(folder)
        studies = {s.name: StudyProgress(s.name, s.total, s.direction) for s in sources}
        for r in store.trials:  # rows from earlier runs count as done
            if r["study"] in studies:
                studies[r["study"]].record(r["status"], r["objective"], r["trial_id"])
        progress = SweepProgress(spec.name, studies, quiet=opts.quiet)
        sched = _Scheduler(spec, sources, store, ctx, concurrency, progress, commit, opts.poll_s, cluster)
        with progress:
            sched.run()
        if recordings == "best":
            warnings += _record_best(spec, store, ctx, {s.name: s.direction for s in sources})
    except BaseException:
        if (sched is None or sched.ran == 0) and not isinstance(sys.exc_info()[1], SweepInterrupted):
            remove_created(created)  # nothing ran: leave no half-made sweep folder
        raise
    finally:
        if mailbox is not None:
            mailbox.close()
        ray_backend.shutdown(cluster)
    rows = store.trials
    best = {}
    for r in _best_rows(spec, rows, {s.name: s.direction for s in sources}):
        best[f"{r['letter']}/{r['algo']}" if spec.kind == "grid" else r["study"]] = (r["trial_id"], r["objective"])
    count = {s: sum(1 for r in rows if r["status"] == s) for s in ("complete", "failed", "pruned")}
    return SweepSummary(
        folder=folder,
        total=sum(s.total for s in sources),
        recorded=len(rows),
        complete=count["complete"],
        failed=count["failed"],
        pruned=count["pruned"],
        ran_now=sched.ran,
        wall_seconds=time.monotonic() - t0,
        concurrency=concurrency,
        resumed=resumed,
        best=best,
        warnings=tuple(warnings),
    )


def _record_best(spec: SweepSpec, store: ResultStore, ctx: TrialContext, direction: dict[str, str]) -> list[str]:
    """Write the recordings of the best trials (made in parallel on Ray, each from the trial's model,
    which the driver sends); a failure here only warns."""
    todo = [r for r in _best_rows(spec, store.trials, direction) if not r.get("recording_path")]
    if not todo:
        return []
    handles = {}
    for r in todo:
        model = Path(r["model_path"]).read_bytes() if r.get("model_path") else None
        handles[ray_backend.submit(record_best, (spec, r, ctx, model), spec.execution.num_cpus_per_trial)] = r
    warnings = []
    pending = list(handles)
    while pending:
        ready = ray_backend.wait(pending, 1.0)
        for h in ready:
            pending.remove(h)
            row = handles[h]
            res = ray_backend.outcome(h)
            if res.error is None:
                values = {"recording_path": res.value[0].path if res.value else None}
                try:
                    write_artifacts(store.folder, res.value, values)
                    row["recording_path"] = values["recording_path"]
                except (OSError, SiLaError) as exc:
                    res = ray_backend.TaskOutcome(error=f"{type(exc).__name__}: {exc}")
            if res.error is not None:
                warnings.append(f"recording of {row['trial_id']} failed: {res.error}")
    store.flush()
    return warnings


def _clean_partial_recordings(folder: Path) -> None:
    """Remove the temporary `.*.partial` files of recordings a killed run was writing (the writer
    renames a finished recording into place, so a .partial is never a result)."""
    rec = folder / "recordings"
    if rec.is_dir():
        for leftover in rec.glob(".*.partial"):
            leftover.unlink(missing_ok=True)
