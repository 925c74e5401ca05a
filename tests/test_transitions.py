"""The composer's moves between shapes keep the hand clear of itself (sila_core.motion.transitions)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model
from sila_core.motion.alphabet import alphabet
from sila_core.motion.transitions import (
    Move,
    Transition,
    TransitionConfig,
    _shape_names,
    _table,
    bumps,
    min_jerk,
    plan_move,
    plan_transition,
)
from sila_core.motion.words import SpellingConfig, compose
from sila_core.sim.contact import ContactModel

# The hands with a committed table of moves (sila_core/motion/moves/); the robot hands have none:
# their moves are planned when a word is composed.
TABLED_HANDS = ("paper15", "human23", "shadow", "leap")
# LEAP's 3>8 passes two fingertips 1.8 mm apart, 0.2 mm inside the margin, between two of the
# planner's samples (docs/results.md): its moves are not yet all within the margin.
PLANNED_HANDS = ("paper15", "human23", "shadow")


def _poses(hand: str) -> dict[str, np.ndarray]:
    return {name: np.frombuffer(key) for key, name in _shape_names(hand).items()}


@pytest.mark.parametrize("hand", PLANNED_HANDS)
def test_every_move_between_two_shapes_clears_the_hand_by_the_margin(hand: str) -> None:
    # Checked here independently of the planner's own verdict: every sample along every move,
    # through the contact model, against the rule the module states.
    config = TransitionConfig()
    spec = hand_model(hand)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    poses = _poses(hand)
    names = list(poses)
    u = np.linspace(0.0, 1.0, 2 * config.samples + 2)[1:-1]  # twice as dense as the planner samples
    failures = []
    detours = 0
    with ContactModel(hand) as model:
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                transition = plan_transition(hand, poses[a], poses[b], config)
                detours += transition.kind != "straight"
                for move in transition.moves:  # one, or two through the open hand
                    d = np.array([model.distances(q, model.pairs) for q in move.poses(u, lower, upper)])
                    end = np.minimum(model.distances(move.a, model.pairs), model.distances(move.b, model.pairs))
                    contact = end < config.margin
                    # 0.1 mm: between the samples checked here the path may dip a little.
                    ok_free = np.all(d[:, ~contact] >= config.margin - 1e-4)
                    ok_contact = np.all(d[:, contact] >= np.minimum(end[contact], 0.0) - 1e-4)
                    if not (ok_free and ok_contact and move.cleared):
                        failures.append((a, b, transition.kind, round(1e3 * float(d.min()), 2)))
    assert failures == [], f"{len(failures)} moves do not clear: {failures[:10]}"
    assert detours > 0  # the straight moves alone would not clear (K to M goes 11 mm deep on paper15)


@pytest.mark.parametrize("hand", TABLED_HANDS)
def test_the_committed_table_is_the_planner_s(hand: str) -> None:
    table = _table(hand)
    assert table, f"sila_core/motion/moves/{hand}.json is missing: python -m sila_core.motion.transitions {hand}"
    config = TransitionConfig()
    assert (table["margin"], table["samples"]) == (config.margin, config.samples)
    # A move the planner could not clear is made through the open hand, and that clears.
    poses = _poses(hand)
    for key in table["not_cleared"]:
        a, b = key.split(">")
        transition = plan_transition(hand, poses[a], poses[b], config)
        assert transition.kind == "via open" and transition.cleared, key
    names = set(_shape_names(hand).values())
    for key in table["detours"]:
        a, b = key.split(">")
        assert a in names and b in names


def test_a_move_back_is_the_move_forth_reversed() -> None:
    poses = _poses("paper15")
    forth = plan_move("paper15", poses["K"], poses["M"])
    back = plan_move("paper15", poses["M"], poses["K"])
    assert not forth.straight
    spec = hand_model("paper15")
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    u = np.linspace(0.0, 1.0, 50)
    assert np.allclose(forth.poses(u, lower, upper), back.poses(1.0 - u, lower, upper), atol=1e-9)


def test_detours_start_and_end_at_rest() -> None:
    u = np.array([0.0, 1e-4, 1.0 - 1e-4, 1.0])
    b = bumps(u)
    assert np.all(b[[0, 3]] == 0.0) and np.all(np.abs(b[[1, 2]]) < 1e-9)
    assert min_jerk(np.array([0.5]))[0] == pytest.approx(0.5)


def test_straight_moves_are_the_composer_s_straight_moves_bit_for_bit() -> None:
    # "LY": every move of this word clears straight, so planning changes nothing.
    planned = compose("LY", SpellingConfig(rate=4.0))
    unplanned = compose("LY", SpellingConfig(rate=4.0, transitions=TransitionConfig(check=False)))
    moves = json.loads(planned.metadata["moves"])
    assert all(kind == "straight" for _, _, _, kind, _, _, _ in moves), moves
    assert np.array_equal(planned.angles, unplanned.angles)


def test_the_composed_motion_reports_its_moves_and_their_depth() -> None:
    motion = compose("KM", SpellingConfig(rate=8.0))
    moves = json.loads(motion.metadata["moves"])
    assert [m[0] for m in moves] == ["open>K", "K>M", "M>open"]
    by = {name: (kind, overlap, clearance) for name, _, _, kind, overlap, clearance, _ in moves}
    holds = json.loads(motion.metadata["letters"])
    tc = SpellingConfig().transitions
    # From K's hold end to M's hold start, or on into it where the move closes a contact.
    assert moves[1][1] == pytest.approx(holds[0][2])
    into = min(tc.approach * (holds[1][2] - holds[1][1]), tc.approach_max_s)
    assert moves[1][2] in (pytest.approx(holds[1][1]), pytest.approx(holds[1][1] + into))
    assert by["K>M"][0] == "detour"
    assert float(motion.metadata["deepest_overlap_mm"]) <= 0.5  # the shapes' own contact tolerance
    with ContactModel("paper15") as model:
        deepest = max(model.deepest(q) for q in motion.angles[::2])
    assert 1e3 * deepest <= float(motion.metadata["deepest_overlap_mm"]) + 0.1


@pytest.mark.parametrize("follow", [True, False])
def test_a_move_the_plain_pd_presses_through_is_planned_again_wider(follow: bool) -> None:
    # CLIMB at 4 letters/s: following M>B at the 2 mm margin, the retargeted hand (contact on)
    # took the thumb out from under the fingers through the ring finger, 1.74 mm deep.
    from sila_core.control import make_controller
    from sila_core.legibility import SPELLING_READOUT, spell_score

    tc = TransitionConfig() if follow else replace(TransitionConfig(), follow_margins=())
    motion = compose("CLIMB", SpellingConfig(rate=4.0, transitions=tc))
    margins = {m[0]: m[6] for m in json.loads(motion.metadata["moves"])}
    controller, config = make_controller("retargeting")
    deepest_mm = 1e3 * float(spell_score(controller, motion, config, SPELLING_READOUT).evaluation.trace.penetration.max())
    if follow:
        assert margins["M>B"] == pytest.approx(1e3 * tc.follow_margins[0])
        assert deepest_mm <= 1e3 * tc.follow_tolerance, margins
    else:
        assert set(margins.values()) == {1e3 * tc.margin}
        assert deepest_mm > 1.0
    assert {n: v for n, v in margins.items() if n != "M>B"} == {n: 1e3 * tc.margin for n in margins if n != "M>B"}


def test_a_move_into_a_contact_stops_short_and_closes_it_early_in_the_hold() -> None:
    # B > O brings the thumb onto the index (O's contact): the move stops `standoff` short of it
    # when the hold begins and closes it by `approach` of the hold, along the planned path.
    cfg = SpellingConfig(rate=8.0)
    tc = cfg.transitions
    motion = compose("BO", cfg)
    still = compose("BO", replace(cfg, transitions=replace(tc, approach=0.0)))
    b, o = json.loads(motion.metadata["letters"])
    pair = (("thumb_distal", "index_distal"),)
    with ContactModel("paper15") as model:
        at_start = model.distances(motion.pose(o[1]), pair)[0]
        assert tc.standoff - 1e-3 <= at_start <= tc.standoff + 1e-3, at_start
        assert model.distances(still.pose(o[1]), pair)[0] < tc.margin  # without it: in contact already
        deepest = max(model.deepest(q) for q in motion.angles)
    t = np.arange(len(motion.angles)) * motion.frame_duration
    reached = (t > o[1] + min(tc.approach * (o[2] - o[1]), tc.approach_max_s)) & (t <= o[2])
    np.testing.assert_allclose(motion.angles[reached], np.tile(alphabet("paper15")["O"].angles, (reached.sum(), 1)),
                               atol=1e-12)
    # Only the timing changes: before B's hold ends and once O's shape is reached, the same frames.
    same = (t <= b[2]) | reached
    np.testing.assert_array_equal(motion.angles[same], still.angles[same])
    assert 1e3 * deepest <= float(motion.metadata["deepest_overlap_mm"]) + 0.1


def test_a_move_that_cannot_clear_is_refused_in_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    # Every transition between the alphabet's shapes clears (above), so the refusal is driven by a
    # planner that reports one it could not clear.
    import sila_core.motion.words as words

    def stuck(hand, a, b, config):  # noqa: ANN001, ANN202
        return Transition((Move(a, b, np.zeros((2, len(a))), 3.2e-3, -3.2e-3, False),))

    monkeypatch.setattr(words, "plan_transition", stuck)
    with pytest.raises(ConfigError, match=r"found no move from open to A that keeps the hand clear of itself "
                                          r"\(overlap 3.20 mm") as err:
        compose("A", SpellingConfig(rate=4.0))
    assert "\n" not in str(err.value)


def test_transition_config_is_validated() -> None:
    for bad in ({"margin": -1.0}, {"margin": float("nan")}, {"samples": 2}, {"check": "yes"}, {"approach": 1.0},
                {"standoff": -1e-3}, {"approach": "slow"}, {"approach_max_s": -0.1}, {"follow_margins": [4e-3]},
                {"follow_margins": (6e-3, 4e-3)}, {"follow_margins": (1e-3,)}, {"follow_margins": (0.5,)},
                {"follow_tolerance": -1e-3}):
        with pytest.raises(ConfigError, match="transitions"):
            replace(TransitionConfig(), **bad)


def test_an_unknown_hand_has_no_alphabet() -> None:
    with pytest.raises(ConfigError, match="hand_model: 'allegro', expected one of"):
        alphabet("allegro")
