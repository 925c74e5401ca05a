"""Self-collision: the hand's collision capsules, the contact projection, feasible shipped shapes."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.evaluation import evaluate_retargeting
from sila_core.model.hand import FINGERS, never_touching_pairs
from sila_core.motion import load_motion
from sila_core.motion.alphabet import ALPHABET
from sila_core.motion.letters import HANDSHAPES
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel, ProjectionConfig, project_frames, tip_pair

TOLERANCE = ProjectionConfig().tolerance
GAP = ProjectionConfig().contact_gap
SHAPES = {n: s for n, s in ALPHABET.items() if s.twin_of is None}
# W's thumb would hold the pinky down; this hand's thumb has no opposition axis, so its distal
# segment reaches no nearer than about 6 mm to the pinky's; the shape stays as designed, 7.6 mm apart.
UNREACHABLE_MM = {"W": 8.0}
# As tests/conftest.py finds the shared data: SILA_SHARED_DATA, else ../shared/data.
AUTHORS = Path(os.environ.get("SILA_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data")) / "deepmimic_motions"
# K before the projection: the thumb tip placed inside the middle fingertip, 9 mm deep.
K_OVERLAPPING = np.array([0.4, 0.8, 0.95, 0, 0, 0, 1.6, 0.45, 0.2, 1.5, 1.7, 0.9, 1.5, 1.7, 0.9])


@pytest.fixture(scope="module")
def model() -> ContactModel:
    with ContactModel() as m:
        yield m


def test_open_hand_and_flat_b_do_not_overlap(model: ContactModel) -> None:
    assert model.overlaps(np.zeros(15)) == []
    assert model.overlaps(HANDSHAPES["B"]) == []


def test_neighbouring_fingers_never_overlap_and_the_pairs_left_out_never_touch() -> None:
    segments = ("proximal", "middle", "distal")
    neighbours = tuple(
        (f"{a}_{s}", f"{b}_{t}") for a, b in zip(FINGERS[1:], FINGERS[2:], strict=False) for s in segments for t in segments
    )
    apart = never_touching_pairs()
    assert set(neighbours) <= set(apart) and len(apart) == 6 * 9  # every pair of the four fingers
    with ContactModel() as full:
        rng = np.random.default_rng(0)
        closest = min(full.distances(rng.uniform(0, 2, 15), apart).min() for _ in range(40))
    assert 0.0 < closest < 2e-3  # side by side they nearly touch, never overlap


def test_parent_child_pairs_are_not_collision_pairs(model: ContactModel) -> None:
    assert ("index_proximal", "index_middle") not in model.pairs and ("palm", "index_proximal") not in model.pairs
    assert ("index_proximal", "index_distal") in model.pairs and ("palm", "thumb_distal") in model.pairs
    assert len(model.pairs) == 16 * 15 // 2 - 15 - len(never_touching_pairs())


@pytest.mark.parametrize("name", SHAPES)
def test_every_shipped_shape_is_feasible_and_keeps_its_contact(model: ContactModel, name: str) -> None:
    shape = SHAPES[name]
    assert model.deepest(shape.angles) <= TOLERANCE, model.overlaps(shape.angles)[:3]
    if shape.contact is not None:
        gap = model.distances(shape.angles, (tip_pair(*shape.contact),))[0]
        assert -TOLERANCE <= gap <= UNREACHABLE_MM.get(name, GAP * 1e3) * 1e-3, (name, gap)
    # A feasible shape is a fixed point of the projection (W's unreachable contact included).
    contacts = (tip_pair(*shape.contact),) if shape.contact else ()
    assert model.project(shape.angles, contacts).moved == 0.0


@pytest.mark.parametrize("name", SHAPES)
def test_held_shape_in_the_simulation_stays_within_the_tolerance(name: str) -> None:
    with HandSim() as sim:
        sim.reset(SHAPES[name].angles)
        deepest = 0.0
        for _ in range(240):
            sim.step(SHAPES[name].angles)
            deepest = max(deepest, sim.penetration())
    assert deepest <= TOLERANCE, (name, deepest)


def test_self_collision_stops_fingers_that_the_switch_off_lets_through() -> None:
    finals = {}
    for on in (False, True):
        with HandSim(SimConfig(self_collision=on)) as sim:
            sim.reset(np.zeros(15))
            for _ in range(480):
                sim.step(K_OVERLAPPING)
            finals[on] = (sim.joint_state()[0], sim.penetration())
    off, on = finals[False], finals[True]
    assert np.abs(off[0] - K_OVERLAPPING).max() < 0.01 and off[1] == 0.0
    assert np.abs(on[0] - K_OVERLAPPING).max() > 0.05 and 0.0 < on[1] < 5e-3


def test_joints_stay_within_limits_under_the_paper_presets_exploration_noise() -> None:
    # The paper preset's policy starts with a 1 rad standard deviation on its targets around 1 rad.
    rng = np.random.default_rng(0)
    with HandSim() as sim:
        sim.reset(np.full(15, 1.0))
        lowest, highest = np.inf, -np.inf
        for _ in range(1000):
            sim.step(1.0 + rng.standard_normal(15))
            q = sim.joint_state()[0]
            lowest, highest = min(lowest, q.min()), max(highest, q.max())
    assert lowest >= -0.05 and highest <= 2.05, (lowest, highest)


def test_projection_removes_overlap_keeps_the_contact_and_is_deterministic(model: ContactModel) -> None:
    contact = tip_pair(0, 2)
    first = model.project(K_OVERLAPPING, (contact,))
    assert first.overlap_before > 5e-3 and first.overlap_after <= TOLERANCE
    assert first.contacts[0] == contact and -TOLERANCE <= first.gaps[0] <= GAP
    assert np.all((first.angles >= 0) & (first.angles <= 2)) and first.moved < 0.3
    again = model.project(K_OVERLAPPING, (contact,))
    np.testing.assert_array_equal(first.angles, again.angles)
    assert model.project(first.angles, (contact,)).moved == 0.0


def test_projection_of_random_poses_is_feasible(model: ContactModel) -> None:
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = rng.uniform(0, 2, 15)
        result = model.project(q)
        assert model.deepest(result.angles) <= TOLERANCE
        assert all(g <= GAP for g in result.gaps)  # pairs that overlapped now just touch


def test_project_frames_moves_only_overlapping_frames() -> None:
    frames = np.stack([np.zeros(15), K_OVERLAPPING, HANDSHAPES["A"]])
    angles, moved = project_frames(frames)
    assert moved[0] == moved[2] == 0.0 and moved[1] > 0.05
    np.testing.assert_array_equal(angles[[0, 2]], frames[[0, 2]])


def test_bad_input_is_refused(model: ContactModel) -> None:
    with pytest.raises(ConfigError, match="15 finite numbers"):
        model.project(np.full(15, np.nan))
    with pytest.raises(ConfigError, match="non-adjacent links"):
        model.project(np.zeros(15), (("index_proximal", "index_middle"),))
    with pytest.raises(ConfigError, match="projection.tolerance"):
        ProjectionConfig(tolerance=-1.0)
    with pytest.raises(ConfigError, match="sim.self_collision"):
        SimConfig(self_collision="yes")  # type: ignore[arg-type]


@pytest.mark.skipif(not AUTHORS.is_dir(), reason="needs ../shared/data/deepmimic_motions (the authors' motions)")
@pytest.mark.parametrize("letter", "ABCDEF")
def test_retargeting_the_authors_letters_stays_within_the_tolerance(letter: str) -> None:
    result = evaluate_retargeting(load_motion(AUTHORS / f"{letter}.txt"))
    assert result.trace.penetration.shape == (2000,)
    assert result.trace.penetration.max() <= TOLERANCE
