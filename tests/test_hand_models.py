"""Every hand model: its URDF is its spec's output, it loads and simulates under PD control with
self-collision on, its forward kinematics and landmarks are the simulator's, and it rests clear
of itself."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from scipy.optimize import minimize

from sila_core.errors import ConfigError
from sila_core.model.hand import JOINT_NAMES
from sila_core.model.hands import HAND_MODELS, HANDS_DIR, check_hand_model, hand_model, urdf_path
from sila_core.model.kinematics import HandKinematics
from sila_core.model.spec import LANDMARK_NAMES, HandSpec, Joint, Link
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel


@pytest.mark.parametrize("name", HAND_MODELS)
def test_committed_urdf_is_the_specs_output(name: str) -> None:
    assert urdf_path(name).read_text() == hand_model(name).urdf(), "run `python -m sila_core.model.hands`"


def test_every_hand_folder_is_a_model_with_a_readme() -> None:
    folders = sorted(d.name for d in HANDS_DIR.iterdir() if d.is_dir() and not d.name.startswith("__"))
    assert folders == sorted(HAND_MODELS)
    for name in HAND_MODELS:
        assert (HANDS_DIR / name / "README.md").is_file(), name


def test_paper15_is_the_papers_hand() -> None:
    spec = hand_model("paper15")
    assert spec.joint_names == JOINT_NAMES
    assert set(spec.lower) == {0.0} and set(spec.upper) == {2.0}
    assert (spec.kp, spec.kd, spec.max_force) == (0.22, 0.87, 100.0)


def test_human23_has_the_human_joints() -> None:
    names = hand_model("human23").joint_names
    assert len(names) == 23
    assert {"forearm_rot", "wrist_flex", "wrist_dev", "thumb_cmc_abd", "thumb_cmc_flex", "thumb_mcp", "thumb_ip"} <= set(names)
    for finger in ("index", "middle", "ring", "pinky"):
        assert [n for n in names if n.startswith(finger)] == [f"{finger}_{j}" for j in ("mcp_abd", "mcp", "pip", "dip")]
    spec = hand_model("human23")
    lower = dict(zip(names, spec.lower, strict=True))
    assert lower["index_mcp"] < 0 and lower["wrist_flex"] < 0  # hyperextension, wrist extension


@pytest.mark.parametrize("name", HAND_MODELS)
def test_urdf_joints_and_limits_are_the_specs(name: str) -> None:
    spec = hand_model(name)
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(urdf_path(name)), useFixedBase=True, physicsClientId=client)
        revolute = []
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            if info[2] == p.JOINT_REVOLUTE:
                revolute.append((info[1].decode(), info[8], info[9]))
        # The joint vector's joints and the coupled ones (which follow a master: not in it).
        expected = [j for j in spec.joints if not j.fixed]
        assert [r[0] for r in revolute] == [j.name for j in expected]
        assert [j.name for j in expected if j.mimic is None] == list(spec.joint_names)
        np.testing.assert_allclose([r[1] for r in revolute], [j.lower for j in expected], atol=1e-8)
        np.testing.assert_allclose([r[2] for r in revolute], [j.upper for j in expected], atol=1e-8)
    finally:
        p.disconnect(client)


@pytest.mark.parametrize("name", HAND_MODELS)
def test_forward_kinematics_and_landmarks_are_the_simulators(name: str) -> None:
    rng = np.random.default_rng(7)
    spec = hand_model(name)
    kin = HandKinematics(hand=name)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    with HandSim(SimConfig(self_collision=False, hand_model=name)) as sim:
        for _ in range(5):
            q = rng.uniform(lower, upper)
            sim.reset(q)
            state = sim.state()
            poses = kin.forward(q)
            np.testing.assert_allclose(poses.positions, state.link_positions, atol=1e-6)
            dots = np.abs(np.sum(poses.quaternions * state.link_quaternions, axis=1))
            np.testing.assert_allclose(dots, 1.0, atol=1e-6)
            marks = kin.landmarks(q)
            assert marks.shape == (len(LANDMARK_NAMES), 3)
            np.testing.assert_allclose(marks[[4, 8, 12, 16, 20]], state.fingertips, atol=1e-6)


@pytest.mark.parametrize("name", HAND_MODELS)
def test_every_hand_simulates_under_pd_within_its_limits(name: str) -> None:
    # Targets that move smoothly (2 rad/s at most) across each joint's range, self-collision on.
    spec = hand_model(name)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    rng = np.random.default_rng(3)
    # Without contact: random targets drive fingers into each other, and a contact can push a
    # joint past its limit (tests/test_self_collision.py covers contact).
    with HandSim(SimConfig(self_collision=False, hand_model=name)) as sim:
        assert sim.num_joints == spec.num_joints and sim.uses_c_calls in (True, False)
        q = np.array(spec.default)
        sim.reset(q)
        goal = rng.uniform(lower, upper)
        lowest, highest = np.full(spec.num_joints, np.inf), np.full(spec.num_joints, -np.inf)
        for k in range(720):
            if k % 120 == 0:
                goal = rng.uniform(lower, upper)
            q = q + np.clip(goal - q, -2.0 / 240, 2.0 / 240)
            sim.step(q)
            angles, velocities = sim.joint_state()
            assert np.all(np.isfinite(angles)) and np.all(np.isfinite(velocities))
            lowest, highest = np.minimum(lowest, angles), np.maximum(highest, angles)
        assert np.all(lowest >= lower - 0.05) and np.all(highest <= upper + 0.05)
        assert np.max(highest - lowest) > 0.5, "the targets should have moved the joints"


@pytest.mark.parametrize("name", HAND_MODELS)
def test_every_hand_holds_its_rest_pose_with_contact_on(name: str) -> None:
    spec = hand_model(name)
    with HandSim(SimConfig(self_collision=True, hand_model=name)) as sim:
        sim.reset(np.array(spec.default))
        for _ in range(480):
            sim.step(np.array(spec.default))
        angles, _ = sim.joint_state()
        assert np.abs(angles - np.array(spec.default)).max() < 0.01
        assert sim.penetration() <= 0.5e-3


@pytest.mark.parametrize("name", HAND_MODELS)
def test_every_hand_rests_clear_of_itself(name: str) -> None:
    with ContactModel(hand=name) as model:
        assert model.deepest(np.array(hand_model(name).default)) <= 0.5e-3
        assert ("palm", "index_middle") in model.pairs or ("index_middle", "palm") in model.pairs


def test_human23_fingers_can_cross_and_the_thumb_can_oppose() -> None:
    # R needs the index and middle fingers to cross; opposition puts the thumb tip on the pinky's.
    kin = HandKinematics(hand="human23")
    names = hand_model("human23").joint_names
    q = dict.fromkeys(names, 0.0)
    q.update(index_mcp_abd=-0.35, index_mcp=0.45, middle_mcp_abd=0.3)
    tips = kin.fingertips(np.array([q[n] for n in names]))
    assert tips[1, 0] < tips[2, 0], "the index tip should pass to the little-finger side of the middle tip"
    assert _closest_thumb_to_pinky("human23") < 0.003
    # On the paper's hand the thumb's one arc stays a finger's width from the pinky's tip: no W.
    assert _closest_thumb_to_pinky("paper15") > 0.015


def _closest_thumb_to_pinky(name: str) -> float:
    """The least distance (m) between the thumb's and the pinky's fingertip over those two fingers' joints."""
    kin, spec = HandKinematics(hand=name), hand_model(name)
    free = [i for i, n in enumerate(spec.joint_names) if n.startswith(("thumb", "pinky"))]
    lo, hi = np.array(spec.lower)[free], np.array(spec.upper)[free]

    def gap(x: np.ndarray) -> float:
        q = np.zeros(spec.num_joints)
        q[free] = x
        tips = kin.fingertips(q)
        return float(np.linalg.norm(tips[0] - tips[4]))

    rng = np.random.default_rng(1)
    return min(minimize(gap, rng.uniform(lo, hi), bounds=list(zip(lo, hi, strict=True)), method="L-BFGS-B").fun
               for _ in range(8))


def test_unknown_hand_model_is_one_line() -> None:
    with pytest.raises(ConfigError, match="hand_model: 'allegro', expected one of paper15, human23, shadow, leap"):
        check_hand_model("allegro")


def test_spec_validation_names_the_fault() -> None:
    palm = Link("palm", "box", size=(0.1, 0.1, 0.1), mass=1.0, inertia=(1e-3, 1e-3, 1e-3))
    seg = Link("a", "segment", length=0.05, radius=0.01)
    marks = (("palm", (0.0, 0.0, 0.0)),) * 21
    with pytest.raises(ConfigError, match="joint j: limits"):
        Joint("j", "palm", "a", lower=1.0, upper=0.0)
    with pytest.raises(ConfigError, match="parent 'b' comes after it or is unknown"):
        HandSpec("h", "h", "palm", (palm, seg), (Joint("j", "b", "a", upper=1.0),), marks)
    with pytest.raises(ConfigError, match="1 landmarks, expected 21"):
        HandSpec("h", "h", "palm", (palm, seg), (Joint("j", "palm", "a", upper=1.0),), marks[:1])


@pytest.mark.parametrize("name", ["shadow", "leap"])
def test_the_landmark_fit_refuses_a_coupled_or_four_fingered_hand(name: str) -> None:
    from sila_core.extraction.fit_tree import TreeSkeleton

    with pytest.raises(ConfigError, match=f"hand model '{name}': coupled joints or an absent finger"):
        TreeSkeleton(name)


def test_coupled_joints_follow_their_master_in_the_kinematics_and_the_simulator() -> None:
    spec = hand_model("shadow")
    assert spec.num_joints == 20 and len([j for j in spec.joints if not j.fixed]) == 24
    names = spec.joint_names
    q = np.array(spec.default)
    q[names.index("index_j2")] = 1.2
    q[names.index("pinky_j2")] = 0.4
    full = spec.full_angles(q)
    assert full["index_j1"] == 1.2 and full["pinky_j1"] == 0.4 and full["middle_j1"] == 0.0
    with HandSim(SimConfig(self_collision=False, hand_model="shadow")) as sim:
        sim.reset(np.array(spec.default))
        for _ in range(480):
            sim.step(q)
        angles, _ = sim.joint_state()
        assert np.abs(angles - q).max() < 0.01
        joints = {p.getJointInfo(sim.body, i, physicsClientId=sim._client)[1].decode(): i
                  for i in range(p.getNumJoints(sim.body, physicsClientId=sim._client))}
        distal = p.getJointState(sim.body, joints["index_j1"], physicsClientId=sim._client)[0]
        assert abs(distal - 1.2) < 0.01  # driven by its master's target
        # The kinematics put the distal link where the simulator has it.
        kin = HandKinematics(hand="shadow")
        np.testing.assert_allclose(kin.forward(angles).positions, sim.state().link_positions, atol=2e-4)


def test_coupling_and_absent_finger_validation_name_the_fault() -> None:
    palm = Link("palm", "box", size=(0.1, 0.1, 0.1), mass=1.0, inertia=(1e-3, 1e-3, 1e-3))
    a, b = Link("a", "segment", length=0.05, radius=0.01), Link("b", "segment", length=0.05, radius=0.01)
    marks = (("palm", (0.0, 0.0, 0.0)),) * 21
    with pytest.raises(ConfigError, match="joint j: mimic"):
        Joint("j", "palm", "a", upper=1.0, mimic=("k", 0.0))
    with pytest.raises(ConfigError, match="follows 'x', expected an earlier revolute joint"):
        HandSpec("h", "h", "palm", (palm, a, b), (Joint("j", "palm", "a", upper=1.0),
                                                  Joint("k", "a", "b", upper=1.0, mimic=("x", 1.0))), marks)
    with pytest.raises(ConfigError, match=r"follows j to \[0, 2\], outside its limits"):
        HandSpec("h", "h", "palm", (palm, a, b), (Joint("j", "palm", "a", upper=1.0),
                                                  Joint("k", "a", "b", upper=1.0, mimic=("j", 2.0))), marks)
    with pytest.raises(ConfigError, match="absent finger 'thumb'"):
        HandSpec("h", "h", "palm", (palm, a), (Joint("j", "palm", "a", upper=1.0),), marks, absent_fingers=("thumb",))
    spaced = list(marks)
    spaced[20] = ("a", (0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match="the absent pinky's four landmarks must be one placeholder point"):
        HandSpec("h", "h", "palm", (palm, a), (Joint("j", "palm", "a", upper=1.0),), tuple(spaced),
                 absent_fingers=("pinky",))
    leap = hand_model("leap")
    assert leap.landmark_present == tuple(not n.startswith("pinky") for n in LANDMARK_NAMES)


def test_the_c_and_python_control_paths_drive_coupled_joints_alike() -> None:
    spec = hand_model("shadow")
    a, b = HandSim(SimConfig(hand_model="shadow")), HandSim(SimConfig(hand_model="shadow"))
    try:
        if not a.uses_c_calls:
            pytest.skip("PyBullet's C API is not reachable here (sila_core.sim.pybullet_capi.unavailable_reason)")
        b.use_python_calls()
        rng = np.random.default_rng(4)
        for sim in (a, b):
            sim.reset(np.array(spec.default))
        for k in range(120):
            if k % 40 == 0:
                target = rng.uniform(spec.lower, spec.upper)
            a.step(target)
            b.step(target)
            np.testing.assert_array_equal(a.state().link_positions, b.state().link_positions)
        assert np.abs(a.joint_state()[0] - np.array(spec.default)).max() > 0.1, "the targets should have moved it"
    finally:
        a.close()
        b.close()


def test_each_hand_names_its_wrist_joints() -> None:
    assert hand_model("paper15").wrist_joints == () and hand_model("leap").wrist_joints == ()
    for name, wrist in (("human23", ("forearm_rot", "wrist_flex", "wrist_dev")), ("shadow", ("wrist_j2", "wrist_j1"))):
        spec = hand_model(name)
        assert tuple(spec.joint_names[i] for i in spec.wrist_joints) == wrist
