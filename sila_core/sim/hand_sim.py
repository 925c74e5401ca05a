"""PyBullet simulation of the SiLa hand with a PD controller per joint.

PD mapping. PyBullet's POSITION_CONTROL motor solves, per joint, for the constraint error
    e = kp * (q_target - q) + kd * (qdot_target - qdot)
and applies at most `max_force` to remove it within one physics step. That is the paper's
eps = kp * dP + kd * dV, with kp = positionGain and kd = velocityGain (dimensionless in
PyBullet's formulation, not N*m/rad). The target velocity is 0 unless given, as in the
authors' code. PyBullet's constraint-based motor is implicit, hence stable for any gain.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from operator import itemgetter

import numpy as np

from sila_core.errors import ConfigError
from sila_core.model.hand import SEGMENT_LINKS, TIP_LINKS
from sila_core.model.hands import DEFAULT_HAND_MODEL, check_hand_model, hand_model, urdf_path
from sila_core.sim.pybullet_capi import CControl
from sila_core.util.quiet_pybullet import pybullet as p

_POSITION, _VELOCITY = itemgetter(0), itemgetter(1)  # of a getJointStates entry


@dataclass(frozen=True)
class SimConfig:
    """Physics and controller settings. Defaults are the authors' (kp 0.22, kd 0.87, 240 Hz)."""

    kp: float = 0.22
    kd: float = 0.87
    max_force: float = 100.0
    time_step: float = 1.0 / 240.0
    substeps: int = 1  # physics steps per control step: control rate = 1 / (time_step * substeps)
    gravity: float = -9.81
    # Fingers, thumb and palm collide with each other (parent-child pairs excluded): a pose the
    # hand cannot take on hardware cannot be taken here either.
    self_collision: bool = True
    # The hand model simulated (sila_core.model.hands); `paper15` is the paper's hand.
    hand_model: str = DEFAULT_HAND_MODEL

    def __post_init__(self) -> None:
        check_hand_model(self.hand_model)
        for name in ("kp", "kd", "max_force", "time_step"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise ConfigError(f"sim.{name}: {v!r} is not a finite number >= 0")
        if self.time_step <= 0:
            raise ConfigError(f"sim.time_step: {self.time_step!r}, expected > 0 seconds")
        if not isinstance(self.self_collision, bool):
            raise ConfigError(f"sim.self_collision: {self.self_collision!r}, expected true or false")
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise ConfigError(f"sim.substeps: {self.substeps!r}, expected an integer >= 1")

    @property
    def control_dt(self) -> float:
        return self.time_step * self.substeps

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class HandState:
    """What the simulator reads each control step (palm frame; the palm is fixed at the origin)."""

    angles: np.ndarray  # (n,) the hand's joints; 15 on paper15
    velocities: np.ndarray  # (n,)
    link_positions: np.ndarray  # (L, 3): the segment links then 5 fingertips (20 on paper15)
    link_quaternions: np.ndarray  # (L, 4) xyzw

    @property
    def fingertips(self) -> np.ndarray:
        return self.link_positions[-5:]


class HandSim:
    """One PyBullet DIRECT client per instance, so several sims in one process never interfere.

    It simulates `config.hand_model` (`sila_core.model.hands`); that hand's revolute joints, in
    its spec's order, are the joint vector of `reset`, `step` and `joint_state`."""

    link_names: tuple[str, ...] = SEGMENT_LINKS + TIP_LINKS  # paper15's; an instance has its hand's

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = config or SimConfig()
        hand = self.config.hand_model
        self.hand = spec = hand_model(hand)
        self.link_names = spec.segment_links + spec.tip_links
        n = self.num_joints = spec.num_joints
        self._lower, self._upper = np.array(spec.lower), np.array(spec.upper)
        self._client = p.connect(p.DIRECT)
        c = self._client
        p.setTimeStep(self.config.time_step, physicsClientId=c)
        p.setGravity(0, 0, self.config.gravity, physicsClientId=c)
        flags = p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT if self.config.self_collision else 0
        self.body = p.loadURDF(str(urdf_path(hand)), useFixedBase=True, flags=flags, physicsClientId=c)
        by_name = {}
        link_by_name = {}
        for i in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, i, physicsClientId=c)
            by_name[info[1].decode()] = i
            link_by_name[info[12].decode()] = i
        self.joint_indices = [by_name[name] for name in spec.joint_names]
        # Coupled joints (HandSpec.coupled): each driven to its multiplier x its master's target.
        self._followers = tuple((by_name[j.name], master, ratio) for j, master, ratio in spec.coupled)
        follower_joints = [f[0] for f in self._followers]
        self.link_index: dict[str, int] = {spec.root: -1, **link_by_name}  # PyBullet's link index by name
        if self.config.self_collision:
            index = self.link_index  # the root (-1) may be one of a pair: the palm, where it is the base
            for a, b in spec.never_touching:  # about 6% of a step: half the pairs, never in contact
                p.setCollisionFilterPair(self.body, self.body, index[a], index[b], 0, physicsClientId=c)
        self.link_indices = [link_by_name[n] for n in self.link_names]
        # Disable PyBullet's default velocity motors so only our controller acts.
        m = n + len(follower_joints)
        self._driven = self.joint_indices + follower_joints
        p.setJointMotorControlArray(
            self.body, self._driven, p.VELOCITY_CONTROL, forces=[0.0] * m, physicsClientId=c
        )
        self._kp = [self.config.kp] * m
        self._kd = [self.config.kd] * m
        self._forces = [self.config.max_force] * m
        self._zeros = [0.0] * m
        self._substeps, self._control_dt = self.config.substeps, self.config.control_dt  # read every step
        # The same calls made from compiled code (sila_core.sim.pybullet_capi); None: pybullet's Python calls.
        self._c = CControl.bind(c, self.body, self.joint_indices, self.config.kp, self.config.kd,
                                self.config.max_force, self.config.substeps, self._followers)
        self.time = 0.0

    @property
    def c_control(self) -> CControl | None:
        """The compiled control step (sila_core.sim.pybullet_capi), or None: pybullet's Python calls."""
        return self._c

    @property
    def uses_c_calls(self) -> bool:
        """Whether the control step's PyBullet calls are made from compiled code."""
        return self._c is not None

    def use_python_calls(self) -> None:
        """Make pybullet's Python functions do the control step, e.g. to compare the two paths."""
        self._c = None

    # ---- lifecycle ------------------------------------------------------------------
    def close(self) -> None:
        self._c = None  # its handle dies with the connection
        if self._client is not None and p.isConnected(self._client):
            p.disconnect(self._client)
        self._client = None  # type: ignore[assignment]

    def __enter__(self) -> HandSim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # best effort; pybullet may already be torn down at exit
        try:
            self.close()
        except Exception:
            pass

    # ---- state ----------------------------------------------------------------------
    def reset(self, angles: np.ndarray, velocities: np.ndarray | None = None, time: float = 0.0) -> None:
        vel = np.zeros(self.num_joints) if velocities is None else velocities
        for k, j in enumerate(self.joint_indices):
            p.resetJointState(self.body, j, float(angles[k]), float(vel[k]), physicsClientId=self._client)
        for j, master, ratio in self._followers:
            p.resetJointState(self.body, j, float(angles[master]) * ratio, float(vel[master]) * ratio,
                              physicsClientId=self._client)
        self.time = time

    def set_pose(self, angles: np.ndarray) -> None:
        """Put the hand in a pose at rest, in one call (for distance queries; `reset` for a run)."""
        values = [[float(a)] for a in angles]
        values += [[float(angles[master]) * ratio] for _, master, ratio in self._followers]
        p.resetJointStatesMultiDof(self.body, self._driven, values, physicsClientId=self._client)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        if self._c is not None:
            n = self.num_joints
            out = np.empty(2 * n)
            self._c.read_into(out)
            return out[:n], out[n:]
        states = p.getJointStates(self.body, self.joint_indices, physicsClientId=self._client)
        return np.array(list(map(_POSITION, states))), np.array(list(map(_VELOCITY, states)))

    def read_joint_state_into(self, out: np.ndarray, offset: int = 0) -> None:
        """Angles into out[offset:offset + n], velocities into the next n (no new arrays)."""
        if self._c is not None:
            self._c.read_into(out, offset)
            return
        states = p.getJointStates(self.body, self.joint_indices, physicsClientId=self._client)
        n = self.num_joints
        out[offset : offset + n] = list(map(_POSITION, states))
        out[offset + n : offset + 2 * n] = list(map(_VELOCITY, states))

    def state(self) -> HandState:
        q, qd = self.joint_state()
        links = p.getLinkStates(
            self.body, self.link_indices, computeForwardKinematics=True, physicsClientId=self._client
        )
        # Indices 4 and 5 are the URDF link frame (0 and 1 would be the centre of mass).
        pos = np.array([s[4] for s in links])
        quat = np.array([s[5] for s in links])
        return HandState(q, qd, pos, quat)

    def penetration(self) -> float:
        """The deepest overlap (m, >= 0) between two of the hand's own links after the last step.

        Reads the contacts the last physics step found; 0 without self-collision."""
        contacts = p.getContactPoints(self.body, self.body, physicsClientId=self._client)
        return max(0.0, *(-c[8] for c in contacts)) if contacts else 0.0

    def save_state(self) -> int:
        """Snapshot the physics state (for one-step lookahead); restore it with restore_state."""
        return p.saveState(physicsClientId=self._client)

    def restore_state(self, state_id: int, time: float, *, discard: bool = False) -> None:
        p.restoreState(stateId=state_id, physicsClientId=self._client)
        self.time = time
        if discard:
            p.removeState(state_id, physicsClientId=self._client)

    # ---- control --------------------------------------------------------------------
    def step(self, targets: np.ndarray, target_velocities: np.ndarray | None = None) -> None:
        """One control step: hold PD targets (clipped to the limits) for `substeps` physics steps."""
        tgt = np.minimum(np.maximum(targets, self._lower), self._upper)  # faster than np.clip
        self.step_clipped(tgt, target_velocities)

    def step_clipped(self, targets: np.ndarray | list[float], target_velocities: np.ndarray | None = None) -> None:
        """`step` for PD targets already within the joint limits (float64 array or list of floats)."""
        if self._c is not None:
            self._c.step(targets if isinstance(targets, np.ndarray) else np.array(targets, dtype=np.float64),
                         target_velocities)
            self.time += self._control_dt
            return
        if isinstance(targets, np.ndarray):
            targets = targets.tolist()
        c = self._client
        tvel = self._zeros if target_velocities is None else list(map(float, target_velocities))
        if self._followers:
            targets = list(targets) + [targets[master] * ratio for _, master, ratio in self._followers]
            if target_velocities is not None:
                tvel = tvel + [tvel[master] * ratio for _, master, ratio in self._followers]
        p.setJointMotorControlArray(
            self.body,
            self._driven,
            p.POSITION_CONTROL,
            targetPositions=targets,
            targetVelocities=tvel,
            positionGains=self._kp,
            velocityGains=self._kd,
            forces=self._forces,
            physicsClientId=c,
        )
        for _ in range(self._substeps):
            p.stepSimulation(physicsClientId=c)
        self.time += self._control_dt
