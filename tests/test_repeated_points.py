"""TPE re-proposes points of a categorical space; a point already trained to completion is not
trained again (its seeds are fixed, so it would give the same objective)."""

from __future__ import annotations

from pathlib import Path

from optuna.distributions import CategoricalDistribution
from optuna.trial import TrialState

from orchestrator.backends.optuna import MAX_REPEATED_ASKS, TRIAL_ID_ATTR, OptunaStudy


def _study(tmp_path: Path, choices: tuple) -> OptunaStudy:
    return OptunaStudy(tmp_path / "study.db", "s", "maximize", {"lr": CategoricalDistribution(choices)}, seed=0,
                       id_prefix="hp", n_startup_trials=1)


def test_a_completed_point_is_told_again_not_issued(tmp_path: Path) -> None:
    study = _study(tmp_path, (1e-4, 3e-4, 1e-3))
    issued = []
    for _ in range(3):
        asked = study.ask()
        issued.append(asked.params["lr"])
        study.tell_complete(asked.number, 100.0 * asked.params["lr"])
    assert sorted(issued) == [1e-4, 3e-4, 1e-3]  # three trainings, three different points
    trials = study.study.get_trials(deepcopy=False)
    repeats = [t for t in trials if TRIAL_ID_ATTR not in t.user_attrs]
    for t in repeats:  # every re-proposed point got its completed trial's value
        assert t.state == TrialState.COMPLETE and t.value == 100.0 * t.params["lr"]


def test_a_used_up_space_still_issues_a_trial(tmp_path: Path) -> None:
    study = _study(tmp_path, (1e-4,))
    first = study.ask()
    study.tell_complete(first.number, 1.0)
    again = study.ask()  # the only point: after MAX_REPEATED_ASKS repeats it is issued anyway
    assert again.params == first.params and again.index == first.index + 1 and again.trial_id != first.trial_id
    told = [t for t in study.study.get_trials(deepcopy=False) if TRIAL_ID_ATTR not in t.user_attrs]
    assert len(told) == MAX_REPEATED_ASKS - 1


def test_a_pruned_or_failed_point_is_not_reused(tmp_path: Path) -> None:
    study = _study(tmp_path, (1e-4,))
    first = study.ask()
    study.tell_pruned(first.number)
    again = study.ask()
    assert again.params == first.params
    assert all(TRIAL_ID_ATTR in t.user_attrs for t in study.study.get_trials(deepcopy=False))
