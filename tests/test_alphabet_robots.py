"""The robot hands' alphabets, retargeted from human23's (sila_core.motion.alphabet_robots)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model
from sila_core.motion import alphabet_human23 as h23
from sila_core.motion import alphabet_robots as ar
from sila_core.motion.alphabet import ALPHABET_HANDS, alphabet
from sila_core.motion.readout import ReadoutConfig, classify
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel


def _distinct(robot: str) -> dict[str, np.ndarray]:
    out: dict[bytes, tuple[str, np.ndarray]] = {}
    for name, s in alphabet(robot).items():
        out.setdefault(s.angles.tobytes(), (name, s.angles))
    return dict(out.values())


@pytest.mark.parametrize("robot", ar.ROBOTS)
def test_the_committed_robot_alphabet_loads_and_is_current(robot: str) -> None:
    assert robot in ALPHABET_HANDS
    table = alphabet(robot)
    spec = hand_model(robot)
    assert list(table) == list(h23.ALPHABET)
    raw = json.loads(ar.table_path(robot).read_text())
    assert raw["inputs_sha256"] == ar.inputs_digest(robot), (
        f"{ar.table_path(robot)} is stale: python -m sila_core.motion.alphabet_robots {robot}")
    assert raw["command"] == f"python -m sila_core.motion.alphabet_robots {robot}" and raw["provenance"]
    for s in table.values():
        assert s.angles.shape == (spec.num_joints,)
        assert np.all(s.angles >= np.array(spec.lower) - 1e-9) and np.all(s.angles <= np.array(spec.upper) + 1e-9)
        assert s.legible == (not s.not_legible)
        if s.twin_of is not None:
            assert np.array_equal(s.angles, table[s.twin_of].angles) and s.twin_reason
    # The template read-out reads each shape as its class (twins as one); a movement letter where
    # its movement ends.
    config = ReadoutConfig(distance="fingertips", hand_model=robot)
    ends = [s.angles if s.movement is None else s.movement.key_poses(s.angles)[-1] for s in table.values()]
    readings = classify(np.array(ends), config)
    assert [table[r.nearest].reads_as for r in readings] == [s.reads_as for s in table.values()]


@pytest.mark.parametrize("robot", ar.ROBOTS)
def test_every_robot_shape_holds_in_the_simulation_without_self_penetration(robot: str) -> None:
    table = alphabet(robot)
    worst = {}
    with ContactModel(robot) as model, HandSim(SimConfig(self_collision=True, hand_model=robot)) as sim:
        for name, q in _distinct(robot).items():
            assert model.deepest(q) <= ar.MAX_OVERLAP, name
            for pair in table[name].contacts:  # the contacts it says it keeps are made
                assert model.distances(q, (pair,))[0] <= ar.CONTACT_GAP, (name, pair)
            sim.reset(q)
            deepest = 0.0
            for _ in range(240):  # 1 s, PD toward the shape
                sim.step(q)
                deepest = max(deepest, sim.penetration())
            worst[name] = deepest
    assert max(worst.values()) <= 0.5e-3, {n: round(1e3 * d, 2) for n, d in worst.items() if d > 0.5e-3}


# A cheap regeneration: a few letters, each a different case (a contact kept, a twin, a missing
# finger or an orientation the robot lacks).
@pytest.mark.parametrize(("robot", "letters"), [("leap", ("F", "9", "G", "Q")), ("shadow", ("D", "Z"))])
def test_a_few_letters_regenerate_to_the_committed_entries(robot: str, letters: tuple[str, ...]) -> None:
    committed = json.loads(ar.table_path(robot).read_text())["letters"]
    fresh = ar.build(robot, letters)["letters"]
    for name in letters:
        assert fresh[name] == committed[name], name


def test_retargeting_a_shape_is_deterministic() -> None:
    from sila_core.model.retarget import RetargetConfig, Retargeter

    rt = Retargeter(RetargetConfig(robot="leap"))
    with ContactModel("leap") as model:
        a, pairs, _ = ar.fit_shape("leap", "O", rt, model)
        b, _, _ = ar.fit_shape("leap", "O", Retargeter(RetargetConfig(robot="leap")), model)
    assert a.tobytes() == b.tobytes() and pairs


def test_reasons_follow_what_was_measured() -> None:
    leap, shadow = alphabet("leap"), alphabet("shadow")
    # LEAP has no little finger: the letters that show it are not legible, for that reason.
    for c in ("I", "Y", "5"):
        assert not leap[c].legible and any(r.startswith("missing finger") for r in leap[c].not_legible), c
    # W's thumb holds the little finger: a contact on a link LEAP lacks.
    assert leap["W"].measured["contact_gaps_mm"]["thumb_distal+pinky_distal"] is None
    # Neither robot turns its forearm: G and H point sideways on human23 only.
    for table in (leap, shadow):
        for c in ("G", "H"):
            assert any(r.startswith("orientation") for r in table[c].not_legible), c
            assert table[c].measured["nearest_orientation"] == "up"
    # LEAP has no wrist: Q is G's shape with the same angles, one class.
    assert leap["Q"].twin_of == "G"
    # LEAP has no wrist: J and Z are held still, J as I's shape.
    assert leap["J"].movement is None and leap["J"].twin_of == "I"
    assert any(r.startswith("movement: held as") for r in leap["J"].not_legible)
    # Shadow's wrist draws them: only the wrist moves, and the stroke's distance from human23's
    # decides the verdict.
    wrist = [hand_model("shadow").joint_names.index(n) for n in ("wrist_j2", "wrist_j1")]
    for c in ("J", "Z"):
        s = shadow[c]
        assert s.movement is not None and sorted(s.movement.joints) == sorted(wrist) and s.twin_of is None
        keys = s.movement.key_poses(s.angles)
        still = np.ones(keys.shape[1], dtype=bool)
        still[wrist] = False
        assert np.all(keys[:, still] == s.angles[still]) and np.ptp(keys[:, wrist], axis=0).max() > 0.3
        assert s.measured["movement_deepest_mm"] <= 1e3 * ar.MAX_OVERLAP
        off = s.measured["movement_stroke_mm"] > ar.MOVEMENT_TOLERANCE
        assert off == any(r.startswith(f"movement: the {s.movement.tracer} draws") for r in s.not_legible), c
    # A legible shape is nearest its own human23 handshape and keeps every contact it needs.
    for table in (leap, shadow):
        for s in table.values():
            if s.legible:
                gaps = s.measured["contact_gaps_mm"].values()
                assert all(g is not None and g <= 0.5 for g in gaps), s.name


def test_bad_input_is_one_line() -> None:
    for call, match in ((lambda: ar.build("allegro"), "robot 'allegro'"),
                        (lambda: ar.build("leap", ("A", "?")), "not in human23's alphabet"),
                        (lambda: ar.load("human23"), "expected one of shadow, leap"),
                        (lambda: ar.handshape("leap", "#"), "has no handshape")):
        with pytest.raises(ConfigError, match=match) as err:
            call()
        assert "\n" not in str(err.value)
    raw = json.loads(ar.table_path("leap").read_text())
    bad = [{**raw, "version": 99}, {**raw, "hand_model": "shadow"},
           {**raw, "letters": {**raw["letters"], "A": {**raw["letters"]["A"], "angles": [9.0] * 16}}},
           {**raw, "letters": {k: v for k, v in raw["letters"].items() if k != "B"}}]
    for data in bad:
        with pytest.raises(ConfigError, match="regenerate it with") as err:
            ar.parse(data, "leap", ar.table_path("leap"))
        assert "\n" not in str(err.value)
    raw = json.loads(ar.table_path("shadow").read_text())
    z = raw["letters"]["Z"]
    for movement in ({**z["movement"], "joints": ["nowhere", "wrist_j1"]},
                     {**z["movement"], "waypoints": z["movement"]["waypoints"][:2]},
                     {**z["movement"], "waypoints": [[9.0, 0.0]] * 4}, {**z["movement"], "tracer": "pinky"}):
        data = {**raw, "letters": {**raw["letters"], "Z": {**z, "movement": movement}}}
        with pytest.raises(ConfigError, match="letter 'Z': movement") as err:
            ar.parse(data, "shadow", ar.table_path("shadow"))
        assert "\n" not in str(err.value)
