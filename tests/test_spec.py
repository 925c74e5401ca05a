"""Sweep specs: validation errors name the key path and what was expected; shipped specs load."""

from __future__ import annotations

from pathlib import Path

import pytest
from sweep_helpers import REPO_ROOT, spec_of, tiny_hp, tiny_pd, write_spec

from orchestrator.spec import dump_spec, load_spec, parse_spec
from orchestrator.trials import train_configs
from sila_core.errors import ConfigError

SHIPPED = sorted((REPO_ROOT / "sweeps").glob("*.yaml"))


def _err(doc) -> str:
    with pytest.raises(ConfigError) as info:
        spec_of(doc)
    return str(info.value)


def test_unknown_key_names_path_and_choices():
    doc = tiny_pd()
    doc["pd_tuning"]["trails_per_bound"] = 3
    msg = _err(doc)
    assert msg.startswith("pd_tuning.trails_per_bound: unknown key")
    assert "trials_per_bound" in msg


def test_wrong_type_names_expected_type():
    doc = tiny_pd(trials_per_bound="3")
    assert _err(doc) == "pd_tuning.trials_per_bound: '3', expected an integer"
    doc = tiny_hp()
    doc["hyperparameter"]["seeds"] = [0, "one"]
    assert _err(doc) == "hyperparameter.seeds[1]: 'one', expected an integer"


def test_out_of_range_and_cross_field_checks():
    assert _err(tiny_pd(bounds=[10, -1])) == "pd_tuning.bounds[1]: -1.0, expected a value > 0"
    assert "pd_tuning.steps: 0, expected a value >= 1" == _err(tiny_pd(steps=0))
    doc = tiny_hp()
    doc["hyperparameter"]["space"]["gamma"] = {"low": 0.99, "high": 0.9}
    assert _err(doc).startswith("hyperparameter.space.gamma: low 0.99 >= high 0.9")
    doc = tiny_hp()
    doc["hyperparameter"]["space"]["momentum"] = {"choices": [0.9]}
    assert _err(doc).startswith("hyperparameter.space.momentum: unknown parameter, expected one of learning_rate")
    doc = tiny_hp()
    doc["execution"]["max_concurrent"] = 0
    assert _err(doc) == "execution.max_concurrent: 0, expected a value >= 1"


def test_kind_sections_and_literals():
    doc = tiny_pd()
    doc["kind"] = "grid"
    assert _err(doc) == "grid: missing, expected a grid section for kind grid"
    doc = tiny_pd()
    doc["recordings"] = "some"
    assert _err(doc) == "recordings: 'some', expected one of 'none', 'best', 'all'"
    doc = {"name": "g", "kind": "grid", "grid": {"algos": ["ppo", "dqn"]}}
    assert _err(doc) == "grid.algos[1]: 'dqn', expected one of 'ppo', 'sac'"
    assert _err({"kind": "pd_tuning", "pd_tuning": {}}) == "name: missing, expected a string"
    assert _err({"name": "../x", "kind": "pd_tuning", "pd_tuning": {}}).startswith("name: '../x', expected letters")


def test_strings_are_never_evaluated(tmp_path: Path):
    doc = tiny_pd(steps="__import__('os').system('touch pwned')")
    assert "expected an integer" in _err(doc)
    path = tmp_path / "evil.yaml"
    path.write_text("name: x\nkind: pd_tuning\npd_tuning: !!python/object/apply:os.system ['touch pwned']\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_spec(path)
    assert not Path("pwned").exists()


def test_yaml_file_errors_carry_the_file_name(tmp_path: Path):
    doc = tiny_pd(trials_per_bound=0)
    path = write_spec(tmp_path, doc)
    with pytest.raises(ConfigError, match=r"pd-test.yaml: pd_tuning.trials_per_bound: 0, expected a value >= 1"):
        load_spec(path)
    with pytest.raises(ConfigError, match="no such spec file"):
        load_spec(tmp_path / "missing.yaml")


def test_bad_training_key_is_caught_before_ray_starts():
    doc = tiny_hp()
    doc["hyperparameter"]["train"]["overrides"] = {"learning_speed": 1}
    with pytest.raises(ConfigError, match=r"^hyperparameter.train: unknown TrainConfig key\(s\) learning_speed"):
        train_configs(spec_of(doc))


def test_resolved_spec_round_trips():
    spec = spec_of(tiny_hp())
    import yaml

    again = parse_spec(yaml.safe_load(dump_spec(spec)), spec.base_dir)
    assert again == spec


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_specs_load_and_validate(path: Path):
    spec = load_spec(path)
    train_configs(spec)
    assert spec.name == path.stem


def test_shipped_specs_are_paired_with_quick_versions():
    names = {p.stem for p in SHIPPED}
    for base in ("pd", "ppo", "sac", "letters"):
        assert base in names and f"{base}-quick" in names


def test_letters_tuned_trains_what_the_decay_grid_ran():
    # docs/results.md's Table II ran as the experiment spec before paper-tuned adopted its decay.
    shipped = train_configs(load_spec(REPO_ROOT / "sweeps" / "letters-tuned.yaml"))
    ran = train_configs(load_spec(REPO_ROOT / "docs" / "experiments" / "2026-12-18-lr-decay-grid.yaml"))
    assert shipped["grid.train.ppo"] == ran["grid.train.ppo"]
    assert shipped["grid.train.ppo"]["algo_params"]["learning_rate_final"] == 3e-5
    # Its SAC column ran as a shorter grid: the same training but for the budget and evaluation interval.
    sac = train_configs(load_spec(REPO_ROOT / "docs" / "experiments" / "2026-12-18-sac-tuned-grid.yaml"))
    budget = {"total_steps", "eval_every"}
    assert {k: v for k, v in shipped["grid.train.sac"].items() if k not in budget} == \
        {k: v for k, v in sac["grid.train.sac"].items() if k not in budget}
    # D and F then ran at the full budget.
    full = train_configs(load_spec(REPO_ROOT / "docs" / "experiments" / "2026-12-18-sac-tuned-DF-2M.yaml"))
    assert shipped["grid.train.sac"] == full["grid.train.sac"]


def test_hand_model_key_picks_the_hand_of_every_trial(tmp_path: Path):
    from orchestrator.provenance import spec_identity
    from orchestrator.trials import resolve_motion, sweep_motions, trial_config

    with pytest.raises(ConfigError, match="hand_model: 'allegro', expected one of paper15, human23, shadow, leap"):
        parse_spec({**tiny_hp(), "hand_model": "allegro"})
    spec = parse_spec({**tiny_hp(), "hand_model": "human23"})
    assert spec.hand_model == "human23" and sweep_motions(spec) == {}  # random:3 is made per trial
    # The shipped letters are paper15's: refused up front for another hand, before Ray starts.
    with pytest.raises(ConfigError, match="shipped letters are paper15's"):
        sweep_motions(parse_spec({**tiny_hp(motion="shipped:A"), "hand_model": "human23"}))
    assert resolve_motion("random:3", ".", "human23").hand_model == "human23"
    with pytest.raises(ConfigError, match="is for hand model 'paper15', expected one for 'human23'"):
        resolve_motion("shipped:A", ".", "human23")
    hp = spec.hyperparameter
    config = trial_config(spec, hp.algo, hp.train, 0, {k: v.low for k, v in hp.space.items()})
    assert config.env.sim.hand_model == "human23"
    # A folder written before hands had names is paper15's, so it still resumes.
    plain = parse_spec(tiny_hp()).to_dict()
    assert spec_identity({k: v for k, v in plain.items() if k != "hand_model"}) == spec_identity(plain)


def test_pd_tuning_simulates_the_specs_hand():
    from sila_core.control.pd_tuning import control_error

    err, result = control_error(0.22, 0.87, 0, 100, "human23")
    assert result.steps == 100 and err.eps_control > 0
    assert control_error(0.22, 0.87, 0, 100, "human23")[0] == err
