"""HandSim's compiled control step (sila_core.sim.pybullet_capi) is pybullet's Python calls, to the last bit."""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np
import pybullet as p
import pytest

from sila_core.env import EnvConfig, ImitationEnv
from sila_core.motion import random_motion
from sila_core.sim import HandSim, SimConfig, pybullet_capi


def _pair(config: SimConfig) -> tuple[HandSim, HandSim]:
    fast, python = HandSim(config), HandSim(config)
    python.use_python_calls()
    assert fast.uses_c_calls and not python.uses_c_calls
    return fast, python


@pytest.fixture(autouse=True)
def _c_path_available() -> None:
    reason = pybullet_capi.unavailable_reason()
    if reason is not None:
        if platform.system() == "Linux" and platform.machine() in ("x86_64", "aarch64") and "SILA_PYBULLET_CAPI" not in os.environ:
            pytest.fail(f"the compiled control step must work on {platform.machine()} Linux: {reason}")
        pytest.skip(f"the compiled control step is not available here: {reason}")


@pytest.mark.parametrize("substeps", [1, 3])
def test_control_step_gives_pybullets_numbers(substeps: int) -> None:
    """Targets inside and outside the limits, with and without target velocities, through
    self-collisions: the joint states after every step and the link poses at the end agree exactly."""
    config = SimConfig(substeps=substeps)
    fast, python = _pair(config)
    rng = np.random.default_rng(substeps)
    start = rng.uniform(0.0, 2.0, 15)
    for sim in (fast, python):
        sim.reset(start)
    for t in range(400):
        targets = rng.uniform(-0.5, 2.5, 15)
        velocities = rng.normal(0.0, 1.0, 15) if t % 3 == 0 else None
        fast.step(targets, velocities)
        python.step(targets, velocities)
        (qa, va), (qb, vb) = fast.joint_state(), python.joint_state()
        np.testing.assert_array_equal(qa, qb, err_msg=f"angles after step {t}")
        np.testing.assert_array_equal(va, vb, err_msg=f"velocities after step {t}")
        out_a, out_b = np.full(40, np.nan), np.full(40, np.nan)
        fast.read_joint_state_into(out_a, 5)
        python.read_joint_state_into(out_b, 5)
        np.testing.assert_array_equal(out_a, out_b)
    assert fast.time == python.time
    a, b = fast.state(), python.state()
    np.testing.assert_array_equal(a.link_positions, b.link_positions)
    np.testing.assert_array_equal(a.link_quaternions, b.link_quaternions)
    fast.close()
    python.close()


def test_env_gives_the_same_observations_and_rewards() -> None:
    motion = random_motion(3)
    config = EnvConfig.residual()
    fast, python = ImitationEnv(motion, config), ImitationEnv(motion, config)
    python.sim.use_python_calls()
    rng = np.random.default_rng(0)
    for seed in (0, 1):
        oa, _ = fast.reset(seed=seed)
        ob, _ = python.reset(seed=seed)
        np.testing.assert_array_equal(oa, ob)
        for _ in range(300):
            action = rng.uniform(-1, 1, 15).astype(np.float32)
            ra, rb = fast.step(action), python.step(action)
            np.testing.assert_array_equal(ra[0], rb[0])
            assert ra[1:4] == rb[1:4]
            assert ra[4] == rb[4]
    fast.close()
    python.close()


def test_a_closed_sim_raises_instead_of_calling_a_dead_handle() -> None:
    sim = HandSim()
    sim.close()
    assert not sim.uses_c_calls
    with pytest.raises((p.error, TypeError)):  # pybullet's own refusal, as without the C path
        sim.step(np.ones(15))


def test_the_environment_variable_turns_the_c_path_off() -> None:
    code = ("from sila_core.sim import pybullet_capi; from sila_core.sim import HandSim; "
            "print(pybullet_capi.unavailable_reason()); print(HandSim().uses_c_calls)")
    env = dict(os.environ, SILA_PYBULLET_CAPI="0")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.splitlines()[-2:] == ["SILA_PYBULLET_CAPI=0 is set", "False"]


def test_symbol_lookup_reads_pybullets_table_and_refuses_other_files(tmp_path) -> None:  # noqa: ANN001
    values = pybullet_capi._symbol_values(p.__file__, ("b3ConnectPhysicsDirect", "sPhysicsClients1", "no_such_symbol"))
    assert set(values) == {"b3ConnectPhysicsDirect", "sPhysicsClients1"}
    assert values["sPhysicsClients1"][1] % 8 == 0 and values["sPhysicsClients1"][1] > 0
    not_elf = tmp_path / "not_elf.so"
    not_elf.write_bytes(b"plain text, not an ELF file")
    with pytest.raises(Exception):  # noqa: B017 - pyelftools' own error type; any error means: no C path
        pybullet_capi._symbol_values(str(not_elf), ("sPhysicsClients1",))


def test_a_handle_that_does_not_answer_for_the_body_is_refused() -> None:
    sim = HandSim()
    c = sim._client
    # A body id that does not exist in this client: the handle check must not bind it.
    assert pybullet_capi.CControl.bind(c, sim.body + 7, sim.joint_indices, 0.22, 0.87, 100.0, 1) is None
    assert pybullet_capi.CControl.bind(c + 10_000, sim.body, sim.joint_indices, 0.22, 0.87, 100.0, 1) is None
    sim.close()
