"""Terminal progress for a sweep: done, running, failed/pruned out of the total, best so far, ETA."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from rich.console import Console
from rich.live import Live
from rich.table import Table


@dataclass
class StudyProgress:
    name: str
    total: int
    direction: str
    done: int = 0
    failed: int = 0
    pruned: int = 0
    running: int = 0
    best: float | None = None
    best_trial: str = ""

    def record(self, status: str, objective: float | None, trial_id: str) -> None:
        self.done += 1
        self.failed += status == "failed"
        self.pruned += status == "pruned"
        if status == "complete" and objective is not None:
            better = self.best is None or (objective < self.best if self.direction == "minimize" else objective > self.best)
            if better:
                self.best, self.best_trial = objective, trial_id


@dataclass
class SweepProgress:
    sweep: str
    studies: dict[str, StudyProgress]
    quiet: bool = False
    started: float = field(default_factory=time.monotonic)
    finished_this_run: int = 0
    _live: Live | None = None

    def __enter__(self) -> SweepProgress:
        if not self.quiet:
            self._live = Live(self._render(), console=Console(stderr=True), refresh_per_second=2, transient=False)
            self._live.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._live is not None:
            self._live.update(self._render())
            self._live.__exit__(None, None, None)

    def record(self, study: str, status: str, objective: float | None, trial_id: str) -> None:
        self.studies[study].record(status, objective, trial_id)
        self.finished_this_run += 1
        self.refresh()

    def set_running(self, counts: dict[str, int]) -> None:
        for name, sp in self.studies.items():
            sp.running = counts.get(name, 0)
        self.refresh()

    def refresh(self) -> None:
        if self._live is not None:
            self._live.update(self._render())

    def eta_seconds(self) -> float | None:
        remaining = sum(s.total - s.done for s in self.studies.values())
        if self.finished_this_run == 0:
            return None
        rate = self.finished_this_run / max(time.monotonic() - self.started, 1e-9)  # trials/s this run
        return remaining / rate

    def _render(self) -> Table:
        elapsed = time.monotonic() - self.started
        eta = self.eta_seconds()
        eta_s = "--" if eta is None else f"{eta:,.0f} s"
        table = Table(title=f"sweep {self.sweep}   elapsed {elapsed:,.0f} s   ETA {eta_s}", title_justify="left")
        for col in ("study", "done", "running", "failed", "pruned", "total", "best", "best trial"):
            table.add_column(col, justify="right" if col not in ("study", "best trial") else "left")
        for s in self.studies.values():
            best = "--" if s.best is None else f"{s.best:.5g}"
            table.add_row(s.name, str(s.done), str(s.running), str(s.failed), str(s.pruned), str(s.total), best,
                          s.best_trial)
        return table
