"""The env's per-step arithmetic fused into one compiled function (numba).

At the authors' 240 Hz control rate a physics step costs under 0.2 ms, so numpy's per-call
overhead (about 25 small array operations for kinematics, reward and observation) would cost
more than the physics. This kernel does the arithmetic of `HandKinematics.forward` (for this hand's
planar finger chains, `FingerChains`) and `reward.imitation_reward` in one call;
`tests/test_step_kernel.py` checks it against them.

`EnvKernels` goes further for the env's own step: the reference sampling, the action-to-target
mapping and the reward/observation write into one preallocated work array, so a step makes
two compiled calls and no numpy temporaries. It repeats the numpy expressions of
`ReferenceMotion.sample`/`pose` and `ImitationEnv.action_to_targets` operation by operation
(scalar IEEE arithmetic, no fastmath), so the numbers are the same to the last bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sila_core.model.kinematics import FingerChains, HandKinematics
from sila_core.sim.pybullet_capi import CControl, check_status, control_kernel, read_kernel


@njit(cache=True, fastmath=False)
def _fk_into(angles, base_t, col_y, col_z, lengths, qb, qbi, positions, quats):  # noqa: ANN001, ANN202
    """positions (20, 3): 15 segment links then 5 tips; quats (20, 4) xyzw (a tip has its distal
    segment's orientation) or an empty array when not wanted."""
    want_quats = quats.shape[0] > 0
    for f in range(5):
        px, py, pz = base_t[f, 0], base_t[f, 1], base_t[f, 2]
        phi = 0.0
        for k in range(3):
            j = 3 * f + k
            positions[j, 0], positions[j, 1], positions[j, 2] = px, py, pz
            phi += angles[j]
            c, s = math.cos(phi), math.sin(phi)
            L = lengths[f, k]
            px += L * (c * col_z[f, 0] - s * col_y[f, 0])
            py += L * (c * col_z[f, 1] - s * col_y[f, 1])
            pz += L * (c * col_z[f, 2] - s * col_y[f, 2])
            if want_quats:
                ch, sh = math.cos(0.5 * phi), math.sin(0.5 * phi)
                sign = 1.0 if ch * qb[f, 3] + sh * qbi[f, 3] >= 0.0 else -1.0
                for d in range(4):
                    quats[j, d] = sign * (ch * qb[f, d] + sh * qbi[f, d])
        positions[15 + f, 0], positions[15 + f, 1], positions[15 + f, 2] = px, py, pz
        if want_quats:
            for d in range(4):
                quats[15 + f, d] = quats[3 * f + 2, d]


@njit(cache=True, fastmath=False)
def step_kernel(  # noqa: ANN201, PLR0913
    q, qd, ref_pose, ref_vel, phase, base_t, col_y, col_z, lengths, qb, qbi,
    scales, weights, root_error, max_obs_velocity, positions, quats, ref_positions, no_quats, errors, values, obs,
):  # noqa: ANN001
    """Fills positions/quats (sim), ref_positions, errors, values (4 each) and obs; returns the reward."""
    return _reward_obs(q, qd, ref_pose, ref_vel, phase, base_t, col_y, col_z, lengths, qb, qbi, scales, weights,
                       root_error, max_obs_velocity, positions, quats, ref_positions, no_quats, errors, values, obs)


@njit(cache=True, fastmath=False, inline="always")
def _reward_obs(  # noqa: ANN202, PLR0913
    q, qd, ref_pose, ref_vel, phase, base_t, col_y, col_z, lengths, qb, qbi,
    scales, weights, root_error, max_obs_velocity, positions, quats, ref_positions, no_quats, errors, values, obs,
):  # noqa: ANN001
    _fk_into(q, base_t, col_y, col_z, lengths, qb, qbi, positions, quats)
    _fk_into(ref_pose, base_t, col_y, col_z, lengths, qb, qbi, ref_positions, no_quats)
    return _terms_obs(q, qd, ref_pose, ref_vel, phase, scales, weights, root_error, max_obs_velocity, positions, quats,
                      ref_positions, errors, values, obs, quats.shape[0] - 5)


@njit(cache=True, fastmath=False, inline="always")
def _terms_obs(  # noqa: ANN202, PLR0913
    q, qd, ref_pose, ref_vel, phase, scales, weights, root_error, max_obs_velocity, positions, quats, ref_positions,
    errors, values, obs, n_segments,
):  # noqa: ANN001
    """The reward terms and the observation from the joints and the link poses (any hand: n joints,
    positions (L, 3) of its segment links then its 5 fingertips, quats of the first n_segments)."""
    n = q.shape[0]
    n_links = positions.shape[0]
    e_pose = 0.0
    e_vel = 0.0
    for j in range(n):
        # Rotation angle of q_sim * q_ref^-1 for rotations about the same axis: w = cos(delta / 2).
        w = abs(math.cos(0.5 * (q[j] - ref_pose[j])))
        a = 2.0 * math.acos(min(w, 1.0))
        e_pose += a * a
        dv = ref_vel[j] - qd[j]
        e_vel += dv * dv
    e_tip = 0.0
    for f in range(n_links - 5, n_links):
        for d in range(3):
            dp = ref_positions[f, d] - positions[f, d]
            e_tip += dp * dp
    errors[0], errors[1], errors[2], errors[3] = e_pose, e_vel, e_tip, root_error
    total = 0.0
    for t in range(4):
        values[t] = math.exp(-scales[t] * errors[t])
        total += weights[t] * values[t]
    # Observation layout: see sila_core.env.
    obs[0] = phase
    for j in range(n):
        obs[1 + j] = q[j]
        obs[1 + n + j] = min(max(qd[j], -max_obs_velocity), max_obs_velocity)
    o = 1 + 2 * n
    for i in range(n_links):
        for d in range(3):
            obs[o + 3 * i + d] = positions[i, d]
    o += 3 * n_links
    for i in range(n_segments):
        for d in range(4):
            obs[o + 4 * i + d] = quats[i, d]
    return total


@njit(cache=True, fastmath=False, inline="always")
def _tree_fk_into(angles, tree, frames, positions, quats):  # noqa: ANN001, ANN202
    """Forward kinematics of any hand (a tree of revolute and fixed joints, `TreeChains`): each
    link's frame from its parent's, its origin and its joint's rotation (Rodrigues); then the
    reported links' positions and, where quats has rows, their orientations (xyzw, w >= 0).

    tree[k]: parent row (-1: the root), origin rotation (9), origin translation (3), axis (3),
    joint index (-1: fixed), reported-link row (-1: none), multiplier of the joint's angle (1, or a
    coupled joint's: its joint index is then its master's). frames[k]: rotation (9), position (3)."""
    want_quats = quats.shape[0] > 0
    for k in range(tree.shape[0]):
        par = int(tree[k, 0])
        r = np.empty(9)
        if par < 0:
            for a in range(9):
                r[a] = tree[k, 1 + a]
            for a in range(3):
                frames[k, 9 + a] = tree[k, 10 + a]
        else:
            for a in range(3):
                for b in range(3):
                    acc = 0.0
                    for c in range(3):
                        acc += frames[par, 3 * a + c] * tree[k, 1 + 3 * c + b]
                    r[3 * a + b] = acc
            for a in range(3):
                acc = frames[par, 9 + a]
                for c in range(3):
                    acc += frames[par, 3 * a + c] * tree[k, 10 + c]
                frames[k, 9 + a] = acc
        j = int(tree[k, 16])
        if j >= 0:
            x, y, z = tree[k, 13], tree[k, 14], tree[k, 15]
            theta = angles[j] * tree[k, 18]  # x 1.0 is exact: an uncoupled joint's angle as it is
            cth, sth = math.cos(theta), math.sin(theta)
            C = 1.0 - cth
            m = (cth + x * x * C, x * y * C - z * sth, x * z * C + y * sth,
                 y * x * C + z * sth, cth + y * y * C, y * z * C - x * sth,
                 z * x * C - y * sth, z * y * C + x * sth, cth + z * z * C)
            for a in range(3):
                for b in range(3):
                    acc = 0.0
                    for c in range(3):
                        acc += r[3 * a + c] * m[3 * c + b]
                    frames[k, 3 * a + b] = acc
        else:
            for a in range(9):
                frames[k, a] = r[a]
        row = int(tree[k, 17])
        if row >= 0:
            for a in range(3):
                positions[row, a] = frames[k, 9 + a]
            if want_quats:
                _quat_into(frames[k], quats[row])


@njit(cache=True, fastmath=False, inline="always")
def _quat_into(f, out):  # noqa: ANN001, ANN202
    """sila_core.model.kinematics.matrix_to_quat_xyzw of the row-major rotation f[0:9]."""
    tr = f[0] + f[4] + f[8]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        x, y, z, w = (f[7] - f[5]) / s, (f[2] - f[6]) / s, (f[3] - f[1]) / s, 0.25 * s
    elif f[0] > f[4] and f[0] > f[8]:
        s = math.sqrt(1.0 + f[0] - f[4] - f[8]) * 2
        x, y, z, w = 0.25 * s, (f[1] + f[3]) / s, (f[2] + f[6]) / s, (f[7] - f[5]) / s
    elif f[4] > f[8]:
        s = math.sqrt(1.0 + f[4] - f[0] - f[8]) * 2
        x, y, z, w = (f[1] + f[3]) / s, 0.25 * s, (f[5] + f[7]) / s, (f[2] - f[6]) / s
    else:
        s = math.sqrt(1.0 + f[8] - f[0] - f[4]) * 2
        x, y, z, w = (f[2] + f[6]) / s, (f[5] + f[7]) / s, 0.25 * s, (f[3] - f[1]) / s
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    sign = 1.0 if w >= 0 else -1.0
    out[0], out[1], out[2], out[3] = sign * x / norm, sign * y / norm, sign * z / norm, sign * w / norm


class StepKernel:
    """Holds the hand's constants and work arrays for `step_kernel`."""

    def __init__(self, chains: FingerChains, scales: np.ndarray, weights: np.ndarray,
                 root_error: float, max_obs_velocity: float) -> None:
        c = chains
        self._consts = (c.base_translation, c.col_y, c.col_z, c.lengths, c.base_quat, c.base_quat_times_x)
        self._scales = np.ascontiguousarray(scales, dtype=np.float64)
        self._weights = np.ascontiguousarray(weights, dtype=np.float64)
        self._root_error = float(root_error)
        self._max_v = float(max_obs_velocity)
        self._no_quats = np.empty((0, 4))

    def __call__(self, q: np.ndarray, qd: np.ndarray, ref_pose: np.ndarray, ref_vel: np.ndarray, phase: float):  # noqa: ANN204
        """Returns (reward, errors (4,), values (4,), sim positions (20, 3), sim quats (20, 4),
        reference positions (20, 3), observation (151,) float32)."""
        positions = np.empty((20, 3))
        quats = np.empty((20, 4))
        ref_positions = np.empty((20, 3))
        errors = np.empty(4)
        values = np.empty(4)
        obs = np.empty(151, dtype=np.float32)
        total = step_kernel(
            q, qd, ref_pose, ref_vel, phase, *self._consts, self._scales, self._weights, self._root_error,
            self._max_v, positions, quats, ref_positions, self._no_quats, errors, values, obs,
        )
        return total, errors, values, positions, quats, ref_positions, obs


# ---- the env's fused step ------------------------------------------------------------
# Layout of EnvKernels.work (float64) for a hand of n joints and L reported links (its segment
# links then its 5 fingertips): name -> (offset, size). The joint blocks come first, so a
# kernel finds them from n alone.
def work_layout(n: int, n_links: int) -> dict[str, slice]:
    fields = (("q", n), ("qd", n), ("ref_pose", n), ("ref_vel", n), ("next_target", n), ("next_pose", n),
              ("next_vel", n), ("targets", n), ("clipped", n), ("positions", 3 * n_links), ("quats", 4 * n_links),
              ("ref_positions", 3 * n_links), ("errors", 4), ("values", 4))
    out, o = {}, 0
    for name, size in fields:
        out[name] = slice(o, o + size)
        o += size
    return out


def obs_size(num_joints: int, num_links: int) -> int:
    """The observation's size for n joints and L reported links (L - 5 segment links, then 5 tips):
    the phase, angles, velocities, link positions and segment orientations."""
    return 1 + 2 * num_joints + 3 * num_links + 4 * (num_links - 5)


# paper15's layout (15 joints, 20 links), and the offsets every hand shares.
WORK_SLICES: dict[str, slice] = work_layout(15, 20)
WORK_SIZE = WORK_SLICES["values"].stop
Q = 0
# Action modes of env_targets.
ABSOLUTE, RESIDUAL_CLIP, RESIDUAL_SYMMETRIC = 0, 1, 2


@njit(cache=True, fastmath=False, inline="always")
def _segment(n_frames, frame_duration, duration, loop, t):  # noqa: ANN001, ANN202
    """ReferenceMotion._locate: segment index and fraction."""
    if loop:
        t = np.fmod(t, duration)  # exact, as math.fmod
        if t < 0:
            t += duration
    else:
        t = min(max(t, 0.0), duration)
    x = t / frame_duration
    i = min(int(x), n_frames - 2)
    return i, x - i


@njit(cache=True, fastmath=False)
def env_measure(work, obs, angles, chain, tree, frames, params, frame_duration, duration, loop, t, t_next):  # noqa: ANN001, ANN201, PLR0913
    """After a physics step (work's q and qd read from the sim): the reference at t
    (ReferenceMotion.sample), the reward and the observation, and the reference at t_next:
    the retargeting target (ReferenceMotion.pose) and pose/velocity (ReferenceMotion.sample).
    `chain`: the planar finger chains of `paper15` (FingerChains), or `tree` and its `frames`
    buffer for any other hand (TreeChains; an empty chain or tree says which). `params`: the
    reward's scales and weights, the root error, the velocity clip, the number of reported links."""
    n_frames, n = angles.shape[0], angles.shape[1]
    ref_pose, ref_vel, next_target, next_pose, next_vel = 2 * n, 3 * n, 4 * n, 5 * n, 6 * n
    i, a = _segment(n_frames, frame_duration, duration, loop, t)
    zero_vel = not loop and (t < 0 or t >= duration)
    for j in range(n):
        lo, hi = angles[i, j], angles[i + 1, j]
        work[ref_pose + j] = lo + a * (hi - lo)
        work[ref_vel + j] = 0.0 if zero_vel else (hi - lo) / frame_duration
    i, a = _segment(n_frames, frame_duration, duration, loop, t_next)
    zero_vel = not loop and (t_next < 0 or t_next >= duration)
    for j in range(n):
        lo, hi = angles[i, j], angles[i + 1, j]
        work[next_target + j] = (1.0 - a) * lo + a * hi
        work[next_pose + j] = lo + a * (hi - lo)
        work[next_vel + j] = 0.0 if zero_vel else (hi - lo) / frame_duration
    if loop:
        phase = np.fmod(t, duration) / duration
        if phase < 0:
            phase += 1.0
    else:
        phase = min(max(t / duration, 0.0), 1.0)
    nl = int(params[10])
    pos, quat = 9 * n, 9 * n + 3 * nl
    ref_pos, err = quat + 4 * nl, quat + 7 * nl
    positions = work[pos:pos + 3 * nl].reshape(nl, 3)
    quats = work[quat:quat + 4 * nl].reshape(nl, 4)
    ref_positions = work[ref_pos:ref_pos + 3 * nl].reshape(nl, 3)
    if tree.shape[0] == 0:
        return _reward_obs(
            work[0:n], work[n:2 * n], work[ref_pose:ref_pose + n], work[ref_vel:ref_vel + n], phase,
            chain[:, 0:3], chain[:, 3:6], chain[:, 6:9], chain[:, 9:12], chain[:, 12:16], chain[:, 16:20],
            params[0:4], params[4:8], params[8], params[9], positions, quats, ref_positions, work[0:0].reshape(0, 4),
            work[err:err + 4], work[err + 4:err + 8], obs,
        )
    _tree_fk_into(work[0:n], tree, frames, positions, quats)
    _tree_fk_into(work[ref_pose:ref_pose + n], tree, frames, ref_positions, work[0:0].reshape(0, 4))
    return _terms_obs(work[0:n], work[n:2 * n], work[ref_pose:ref_pose + n], work[ref_vel:ref_vel + n], phase,
                      params[0:4], params[4:8], params[8], params[9], positions, quats, ref_positions,
                      work[err:err + 4], work[err + 4:err + 8], obs, nl - 5)


@njit(cache=True, fastmath=False)
def env_targets(action, reference, q, work, mode, feedback_gain, residual_scale, lower, upper):  # noqa: ANN001, ANN201
    """ImitationEnv.action_to_targets into work's targets, and those clipped to the joint limits
    (what HandSim.step applies) into its clipped block. `reference`: the retargeting target;
    `lower`, `upper`: each joint's limits."""
    n = action.shape[0]
    targets, clipped = 7 * n, 8 * n
    for j in range(n):
        a = min(max(float(action[j]), -1.0), 1.0)
        lo, hi = lower[j], upper[j]
        if mode == ABSOLUTE:
            # The paper's PD target = action + 1 on [0, 2]: the middle of the range plus half its width.
            half = 0.5 * (hi - lo)
            target = a * half + (lo + half)
        else:
            ref = reference[j]
            if feedback_gain != 0.0:
                ref = ref + feedback_gain * (ref - q[j])
                ref = min(max(ref, lo), hi)
            if mode == RESIDUAL_SYMMETRIC:
                width = min(residual_scale, min(ref - lo, hi - ref))
                target = ref + max(width, 0.0) * a
            else:
                target = min(max(ref + residual_scale * a, lo), hi)
        work[targets + j] = target
        work[clipped + j] = min(max(target, lo), hi)


@njit(cache=True, fastmath=False)
def env_step_c(fn, ints, indices, gains, zeros, sensor, action, work, obs, angles, chain, tree, frames, params, consts,  # noqa: ANN001, ANN201, PLR0913
               t, t_next):
    """ImitationEnv.step through PyBullet's C API (sila_core.sim.pybullet_capi) in one call: env_targets
    from the reference in work's next_target, the control step, the joint read, then env_measure at
    t (the sim time after the step). `consts`: the target mode, feedback gain, residual scale, the
    motion's frame duration, duration and loop flag, then each joint's lower and upper limit.
    Returns (status, reward): status 0, or PyBullet's unexpected answer (the reward is then meaningless)."""
    n = action.shape[0]
    env_targets(action, work[4 * n:5 * n], work[0:n], work, int(consts[0]), consts[1], consts[2],
                consts[6:6 + n], consts[6 + n:6 + 2 * n])
    status = control_kernel(fn, ints, indices, gains, work[8 * n:9 * n], zeros)
    if status == 0:
        status = read_kernel(fn, ints, indices, sensor, work, Q)
    if status != 0:
        return status, 0.0
    return 0, env_measure(work, obs, angles, chain, tree, frames, params, consts[3], consts[4], consts[5] != 0.0,
                          t, t_next)


@njit(cache=True, fastmath=False)
def tracking_features(obs, next_pose, next_vel, out):  # noqa: ANN001, ANN201
    """sila_core.learning.features' "tracking" inputs: the phase, the (clipped) velocities, the
    reference pose at the next control time minus the observed angles, the reference velocity."""
    n = next_pose.shape[0]
    out[0] = obs[0]
    for j in range(n):
        out[1 + j] = obs[1 + n + j]
        out[1 + n + j] = np.float32(next_pose[j] - np.float64(obs[1 + j]))
        out[1 + 2 * n + j] = np.float32(next_vel[j])


class TreeChains:
    """Any hand's kinematic tree as the rows `_tree_fk_into` reads, from its URDF (the numbers the
    simulator loads): per link in parent-before-child order, its parent row, origin, axis, joint
    index and, for the links the env reports (segment links then fingertips), their row; a coupled
    joint has its master's index and its multiplier."""

    def __init__(self, kinematics: HandKinematics) -> None:
        specs = kinematics._specs
        row_of = {name: k for k, name in enumerate(kinematics.link_names)}
        order = {s.child: k for k, s in enumerate(specs)}
        joint_of = {name: j for j, name in enumerate(kinematics.hand.joint_names)}
        rows = []
        for s in specs:
            driver, ratio = (s.name, 1.0) if s.mimic is None else s.mimic
            rows.append([
                order.get(s.parent, -1), *s.rotation.reshape(9), *s.translation,
                *(s.axis if s.axis is not None else (0.0, 0.0, 0.0)),
                joint_of[driver] if s.axis is not None else -1, row_of.get(s.child, -1), ratio,
            ])
        self.tree = np.ascontiguousarray(rows, dtype=np.float64)
        self.n_links = len(kinematics.link_names)


class EnvKernels:
    """The env's work array and the constants of its two per-step calls, for one hand: `paper15`
    through its planar finger chains (FingerChains), any other through its tree (TreeChains)."""

    def __init__(self, kinematics: HandKinematics, scales: np.ndarray, weights: np.ndarray,
                 root_error: float, max_obs_velocity: float) -> None:
        n, n_links = kinematics.hand.num_joints, len(kinematics.link_names)
        self.slices = work_layout(n, n_links)
        self.work = np.zeros(self.slices["values"].stop)
        try:
            c = FingerChains(hand=kinematics.hand.name)
        except ValueError:  # not planar chains: the general tree
            self._chain = np.zeros((0, 20))
            tree = TreeChains(kinematics)
            self._tree = tree.tree
            self._frames = np.zeros((tree.tree.shape[0], 12))
        else:
            self._chain = np.ascontiguousarray(np.concatenate(
                [c.base_translation, c.col_y, c.col_z, c.lengths, c.base_quat, c.base_quat_times_x], axis=1),
                dtype=np.float64)
            self._tree = np.zeros((0, 19))
            self._frames = np.zeros((0, 12))
        self.obs_size = obs_size(n, n_links)
        self._params = np.concatenate([np.asarray(scales, dtype=np.float64), np.asarray(weights, dtype=np.float64),
                                       [float(root_error), float(max_obs_velocity), float(n_links)]])

    def view(self, name: str) -> np.ndarray:
        return self.work[self.slices[name]]

    def step_c(self, c: CControl, action: np.ndarray, consts: np.ndarray, angles: np.ndarray, t: float,
               t_next: float) -> tuple[float, np.ndarray]:
        """(reward, observation) after one control step through `c`; see env_step_c."""
        obs = np.empty(self.obs_size, dtype=np.float32)
        status, total = env_step_c(c.fn, c.ints, c.indices, c.gains, c.zeros, c.sensor, action, self.work, obs, angles,
                                   self._chain, self._tree, self._frames, self._params, consts, t, t_next)
        check_status(status)
        return total, obs

    def measure(self, angles: np.ndarray, frame_duration: float, duration: float, loop: bool,
                t: float, t_next: float) -> tuple[float, np.ndarray]:
        """(reward, observation) for work's q and qd at time t; see env_measure."""
        obs = np.empty(self.obs_size, dtype=np.float32)
        total = env_measure(self.work, obs, angles, self._chain, self._tree, self._frames, self._params,
                            frame_duration, duration, loop, t, t_next)
        return total, obs
