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

from sila_core.model.kinematics import FingerChains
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
    e_pose = 0.0
    e_vel = 0.0
    for j in range(15):
        # Rotation angle of q_sim * q_ref^-1 for rotations about the same axis: w = cos(delta / 2).
        w = abs(math.cos(0.5 * (q[j] - ref_pose[j])))
        a = 2.0 * math.acos(min(w, 1.0))
        e_pose += a * a
        dv = ref_vel[j] - qd[j]
        e_vel += dv * dv
    e_tip = 0.0
    for f in range(15, 20):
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
    for j in range(15):
        obs[1 + j] = q[j]
        obs[16 + j] = min(max(qd[j], -max_obs_velocity), max_obs_velocity)
    for i in range(20):
        for d in range(3):
            obs[31 + 3 * i + d] = positions[i, d]
    for i in range(15):
        for d in range(4):
            obs[91 + 4 * i + d] = quats[i, d]
    return total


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
# Layout of EnvKernels.work (float64): name -> (offset, size).
_WORK_FIELDS = (("q", 15), ("qd", 15), ("ref_pose", 15), ("ref_vel", 15), ("next_target", 15), ("next_pose", 15),
                ("next_vel", 15), ("positions", 60), ("quats", 80), ("ref_positions", 60), ("errors", 4),
                ("values", 4), ("targets", 15), ("clipped", 15))
WORK_SLICES: dict[str, slice] = {}
_o = 0
for _name, _n in _WORK_FIELDS:
    WORK_SLICES[_name] = slice(_o, _o + _n)
    _o += _n
WORK_SIZE = _o
Q, QD, REF_POSE, REF_VEL, NEXT_TARGET, NEXT_POSE, NEXT_VEL, POSITIONS, QUATS, REF_POSITIONS, ERRORS, VALUES, TARGETS, CLIPPED = (
    WORK_SLICES[n].start for n, _ in _WORK_FIELDS)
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
def env_measure(work, obs, angles, chain, params, frame_duration, duration, loop, t, t_next):  # noqa: ANN001, ANN201, PLR0913
    """After a physics step (work[Q], work[QD] read from the sim): the reference at t
    (ReferenceMotion.sample), the reward and the observation, and the reference at t_next:
    the retargeting target (ReferenceMotion.pose) and pose/velocity (ReferenceMotion.sample).
    `chain` and `params`: EnvKernels' packed constants (few arguments: each costs ~0.3 us)."""
    n = angles.shape[0]
    i, a = _segment(n, frame_duration, duration, loop, t)
    zero_vel = not loop and (t < 0 or t >= duration)
    for j in range(15):
        lo, hi = angles[i, j], angles[i + 1, j]
        work[REF_POSE + j] = lo + a * (hi - lo)
        work[REF_VEL + j] = 0.0 if zero_vel else (hi - lo) / frame_duration
    i, a = _segment(n, frame_duration, duration, loop, t_next)
    zero_vel = not loop and (t_next < 0 or t_next >= duration)
    for j in range(15):
        lo, hi = angles[i, j], angles[i + 1, j]
        work[NEXT_TARGET + j] = (1.0 - a) * lo + a * hi
        work[NEXT_POSE + j] = lo + a * (hi - lo)
        work[NEXT_VEL + j] = 0.0 if zero_vel else (hi - lo) / frame_duration
    if loop:
        phase = np.fmod(t, duration) / duration
        if phase < 0:
            phase += 1.0
    else:
        phase = min(max(t / duration, 0.0), 1.0)
    return _reward_obs(
        work[Q:Q + 15], work[QD:QD + 15], work[REF_POSE:REF_POSE + 15], work[REF_VEL:REF_VEL + 15], phase,
        chain[:, 0:3], chain[:, 3:6], chain[:, 6:9], chain[:, 9:12], chain[:, 12:16], chain[:, 16:20],
        params[0:4], params[4:8], params[8], params[9],
        work[POSITIONS:POSITIONS + 60].reshape(20, 3), work[QUATS:QUATS + 80].reshape(20, 4),
        work[REF_POSITIONS:REF_POSITIONS + 60].reshape(20, 3), work[0:0].reshape(0, 4), work[ERRORS:ERRORS + 4],
        work[VALUES:VALUES + 4], obs,
    )


@njit(cache=True, fastmath=False)
def env_targets(action, reference, q, work, mode, feedback_gain, residual_scale, lower, upper):  # noqa: ANN001, ANN201
    """ImitationEnv.action_to_targets into work[TARGETS], and those clipped to the joint limits
    (what HandSim.step applies) into work[CLIPPED]. `reference`: the retargeting target."""
    for j in range(15):
        a = min(max(float(action[j]), -1.0), 1.0)
        if mode == ABSOLUTE:
            target = a + 1.0
        else:
            ref = reference[j]
            if feedback_gain != 0.0:
                ref = ref + feedback_gain * (ref - q[j])
                ref = min(max(ref, lower), upper)
            if mode == RESIDUAL_SYMMETRIC:
                width = min(residual_scale, min(ref - lower, upper - ref))
                target = ref + max(width, 0.0) * a
            else:
                target = min(max(ref + residual_scale * a, lower), upper)
        work[TARGETS + j] = target
        work[CLIPPED + j] = min(max(target, lower), upper)


@njit(cache=True, fastmath=False)
def env_step_c(fn, ints, indices, gains, zeros, sensor, action, work, obs, angles, chain, params, consts, t, t_next):  # noqa: ANN001, ANN201, PLR0913
    """ImitationEnv.step through PyBullet's C API (sila_core.sim.pybullet_capi) in one call: env_targets
    from the reference in work[NEXT_TARGET], the control step, the joint read, then env_measure at
    t (the sim time after the step). `consts`: the target mode, feedback gain, residual scale,
    joint limits, then the motion's frame duration, duration and loop flag. Returns (status, reward):
    status 0, or PyBullet's unexpected answer (the reward is then meaningless)."""
    env_targets(action, work[NEXT_TARGET:NEXT_TARGET + 15], work[Q:Q + 15], work, int(consts[0]), consts[1], consts[2],
                consts[3], consts[4])
    status = control_kernel(fn, ints, indices, gains, work[CLIPPED:CLIPPED + 15], zeros)
    if status == 0:
        status = read_kernel(fn, ints, indices, sensor, work, Q)
    if status != 0:
        return status, 0.0
    return 0, env_measure(work, obs, angles, chain, params, consts[5], consts[6], consts[7] != 0.0, t, t_next)


@njit(cache=True, fastmath=False)
def tracking_features(obs, next_pose, next_vel, out):  # noqa: ANN001, ANN201
    """sila_core.learning.features' "tracking" inputs: the phase, the (clipped) velocities, the
    reference pose at the next control time minus the observed angles, the reference velocity."""
    out[0] = obs[0]
    for j in range(15):
        out[1 + j] = obs[16 + j]
        out[16 + j] = np.float32(next_pose[j] - np.float64(obs[1 + j]))
        out[31 + j] = np.float32(next_vel[j])


class EnvKernels:
    """The env's work array and the constants of its two per-step calls."""

    def __init__(self, chains: FingerChains, scales: np.ndarray, weights: np.ndarray,
                 root_error: float, max_obs_velocity: float) -> None:
        c = chains
        self.work = np.zeros(WORK_SIZE)
        self._chain = np.ascontiguousarray(np.concatenate(
            [c.base_translation, c.col_y, c.col_z, c.lengths, c.base_quat, c.base_quat_times_x], axis=1), dtype=np.float64)
        self._params = np.concatenate([np.asarray(scales, dtype=np.float64), np.asarray(weights, dtype=np.float64),
                                       [float(root_error), float(max_obs_velocity)]])

    def view(self, name: str) -> np.ndarray:
        return self.work[WORK_SLICES[name]]

    def step_c(self, c: CControl, action: np.ndarray, consts: np.ndarray, angles: np.ndarray, t: float,
               t_next: float) -> tuple[float, np.ndarray]:
        """(reward, observation) after one control step through `c`; see env_step_c."""
        obs = np.empty(151, dtype=np.float32)
        status, total = env_step_c(c.fn, c.ints, c.indices, c.gains, c.zeros, c.sensor, action, self.work, obs, angles,
                                   self._chain, self._params, consts, t, t_next)
        check_status(status)
        return total, obs

    def measure(self, angles: np.ndarray, frame_duration: float, duration: float, loop: bool,
                t: float, t_next: float) -> tuple[float, np.ndarray]:
        """(reward, observation) for work[Q], work[QD] at time t; see env_measure."""
        obs = np.empty(151, dtype=np.float32)
        total = env_measure(self.work, obs, angles, self._chain, self._params, frame_duration, duration, loop, t, t_next)
        return total, obs
