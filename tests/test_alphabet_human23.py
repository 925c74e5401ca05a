"""The manual alphabet on `human23`: its classes apart, its contacts made, no overlap, held in the
simulation, oriented where ASL orients it, J and Z drawn."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model
from sila_core.motion import alphabet_human23 as abc
from sila_core.motion.alphabet import ALPHABET as PAPER15
from sila_core.motion.alphabet import alphabet
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel, ProjectionConfig

TOLERANCE = ProjectionConfig().tolerance  # 0.5 mm
GAP = ProjectionConfig().contact_gap  # 0.5 mm
SPEC = hand_model("human23")
SHAPES = abc.ALPHABET
DISTINCT = {n: s for n, s in SHAPES.items() if s.twin_of is None and s.movement is None}


@pytest.fixture(scope="module")
def model() -> ContactModel:
    with ContactModel(hand="human23") as m:
        yield m


def test_36_entries_32_classes_and_only_the_asl_twins() -> None:
    assert set(SHAPES) == set("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789")
    assert {n: s.twin_of for n, s in SHAPES.items() if s.twin_of} == {"0": "O", "2": "V", "6": "W", "9": "F"}
    assert len(abc.CLASSES) >= 32 and set(abc.CLASSES) == {s.reads_as for s in SHAPES.values()}
    for name, s in SHAPES.items():
        assert s.angles.shape == (23,) and not s.angles.flags.writeable, name
        assert np.all(s.angles >= np.array(SPEC.lower)) and np.all(s.angles <= np.array(SPEC.upper)), name
        np.testing.assert_array_equal(s.angles, np.round(s.angles, 3))  # rounded to 1e-3 rad
        assert s.description and "Lifeprint" in s.source and s.orientation in abc.ORIENTATIONS
        assert list(s.by_joint) == list(SPEC.joint_names)
        if s.twin_of:
            assert s.twin_reason and SHAPES[s.twin_of].twin_of is None
            np.testing.assert_array_equal(s.angles, SHAPES[s.twin_of].angles)


def test_the_alphabet_of_each_hand() -> None:
    assert alphabet() is PAPER15 and alphabet("paper15") is PAPER15 and alphabet("human23") is SHAPES
    with pytest.raises(ConfigError, match="hand_model"):
        alphabet("paper16")
    assert abc.handshape("q").name == "Q"
    with pytest.raises(ConfigError, match=r"character '\?' has no handshape"):
        abc.handshape("?")


def test_every_pair_of_classes_differs_by_20_mm_or_45_degrees_or_a_movement() -> None:
    for a, b in itertools.combinations(abc.CLASSES, 2):
        sa, sb = SHAPES[a], SHAPES[b]
        apart = abc.shape_distance_mm(sa.angles, sb.angles)
        turned = abc.orientation_difference_deg(sa.angles, sb.angles)
        assert apart >= 20.0 or turned >= 45.0 or sa.movement or sb.movement, (a, b, apart, turned)
    # The pairs ASL tells apart by orientation or movement alone share their handshape here.
    for a, b in (("K", "P"), ("G", "Q"), ("U", "H")):
        assert abc.shape_distance_mm(SHAPES[a].angles, SHAPES[b].angles) < 1e-6
        assert abc.orientation_difference_deg(SHAPES[a].angles, SHAPES[b].angles) >= 45.0
    for a, b in (("I", "J"), ("1", "Z")):
        np.testing.assert_array_equal(SHAPES[a].angles, SHAPES[b].angles)
    # K and V: the same fingers up, told apart by the thumb and the middle finger.
    k, v = abc.fingertips_in_palm(SHAPES["K"].angles), abc.fingertips_in_palm(SHAPES["V"].angles)
    assert abc.shape_distance_mm(SHAPES["K"].angles, SHAPES["V"].angles) >= 20.0
    moved = np.linalg.norm(k - v, axis=1)
    assert moved[[0, 2]].min() > 0.03 and moved[[0, 2]].min() > 2 * moved[[1, 3, 4]].max()


def test_every_required_contact_touches(model: ContactModel) -> None:
    touching = {n for n, s in SHAPES.items() if s.contacts}
    assert set("TMNSEOXWFDKR") <= touching
    for name, s in SHAPES.items():
        if s.contacts:
            gaps = model.distances(s.angles, s.contacts)
            assert np.all(gaps <= GAP) and np.all(gaps >= -TOLERANCE), (name, s.contacts, gaps)
    pairs = {n: set(SHAPES[n].contacts) for n in SHAPES}
    assert {("thumb_distal", "index_middle"), ("thumb_distal", "middle_middle")} <= pairs["T"]  # between the two
    assert ("thumb_distal", "ring_middle") in pairs["M"] and ("thumb_distal", "middle_middle") in pairs["N"]
    assert ("thumb_distal", "pinky_distal") in pairs["W"] and ("index_proximal", "middle_proximal") in pairs["R"]


def test_r_crosses_the_index_over_the_middle() -> None:
    tips = abc.fingertips_in_palm(SHAPES["R"].angles)
    assert tips[1, 0] < tips[2, 0] - 0.005  # the index tip on the pinky's side of the middle's: they swapped


def test_no_shape_overlaps_itself_and_each_is_a_fixed_point_of_the_projection(model: ContactModel) -> None:
    for name, s in DISTINCT.items():
        assert model.deepest(s.angles) <= TOLERANCE, (name, model.overlaps(s.angles)[:3])
        assert model.project(s.angles, s.contacts).moved == 0.0, name


def test_every_shape_held_in_the_simulation_stays_within_the_tolerance_and_near_the_shape() -> None:
    kin = abc._kinematics()
    with HandSim(SimConfig(self_collision=True, hand_model="human23")) as sim:
        for name, s in DISTINCT.items():
            sim.reset(s.angles)
            deepest = 0.0
            for _ in range(240):
                sim.step(s.angles)
                deepest = max(deepest, sim.penetration())
            q, _ = sim.joint_state()
            assert deepest <= TOLERANCE, (name, deepest)
            assert np.abs(q - s.angles).max() < 0.03, name
            assert np.abs(kin.fingertips(q) - kin.fingertips(s.angles)).max() < 1e-3, name


def test_orientation_where_asl_defines_it() -> None:
    def axes(name: str) -> tuple[np.ndarray, np.ndarray]:
        r = abc.palm_rotation(SHAPES[name].angles)
        return r[:, 2], -r[:, 1]  # the finger axis, the palm's normal

    fingers, normal = axes("A")
    np.testing.assert_allclose(fingers, (0, 0, 1), atol=1e-9)
    np.testing.assert_allclose(normal, (0, -1, 0), atol=1e-9)  # toward the viewer
    for name in ("G", "H"):  # sideways: level, to the signer's left (+x), the palm down
        fingers, normal = axes(name)
        assert fingers[0] > 0.98 and normal[2] < -0.98, name
    for name in ("P", "Q"):  # pointing at the viewer, as far down as the wrist's 80 degrees take it
        fingers, normal = axes(name)
        assert fingers[1] < -0.98 and abs(np.degrees(np.arcsin(fingers[2])) - 10.0) < 0.1 and normal[2] < -0.98, name
    fw = abc._kinematics().forward(SHAPES["P"].angles)
    middle = fw.position("middle_tip") - fw.position("middle_distal")
    assert np.degrees(np.arcsin(middle[2] / np.linalg.norm(middle))) < -45.0  # P's middle finger points down


def _tip_path(letter: str, frames: int = 61) -> tuple[np.ndarray, np.ndarray]:
    path = abc.movement_path(letter, frames)
    tip = abc.TIP_NAMES.index(SHAPES[letter].movement.tracer)
    return path, np.array([abc._kinematics().fingertips(q)[tip] for q in path])


def test_movements_keep_their_handshape_and_move_only_the_wrist() -> None:
    for letter in abc.MOVEMENTS:
        path, _ = _tip_path(letter)
        assert path.shape == (61, 23)
        np.testing.assert_array_equal(path[0], SHAPES[letter].angles)
        np.testing.assert_array_equal(path[:, 3:], np.broadcast_to(SHAPES[letter].angles[3:], (61, 20)))
        assert np.all(path >= np.array(SPEC.lower)) and np.all(path <= np.array(SPEC.upper))
    with pytest.raises(ConfigError, match="not a movement"):
        abc.movement_path("A")
    with pytest.raises(ConfigError, match="frames"):
        abc.movement_path("J", 1)


def test_z_is_drawn_by_the_index() -> None:
    path, tip = _tip_path("Z")
    span = tip.max(axis=0) - tip.min(axis=0)
    assert span[0] > 0.02 and span[2] > 0.02  # across and down, in the viewer's plane
    # The four corners, at the waypoints: top at the thumb's side (+x, the signer's left), top to
    # the other side, the diagonal back down, and across the bottom.
    c = tip[[15, 30, 45, 60]]
    assert c[0, 0] - c[1, 0] > 0.02 and c[2, 0] - c[3, 0] > 0.02 and c[2, 0] - c[1, 0] > 0.02
    assert min(c[0, 2], c[1, 2]) - max(c[2, 2], c[3, 2]) > 0.02


def test_j_is_drawn_by_the_pinky() -> None:
    path, tip = _tip_path("J")
    down = tip[0, 2] - tip[:31, 2].min()
    hook = tip[-1, 0] - tip[30, 0]
    assert down > 0.02 and hook > 0.02  # the stem down, then the hook toward the thumb's side
