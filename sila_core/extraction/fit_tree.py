"""A hand with a wrist and forearm (`human23`) fitted to each frame's landmarks.

`fit.py` fits `paper15`, a palm with five planar fingers, under a free palm rotation. A hand whose
root is the elbow (`human23`: forearm rotation, wrist flexion and deviation, finger abduction,
thumb opposition) has its own joints for the palm's orientation, so here the rotation from the
camera to the hand's root frame is fixed (`CAMERA_TO_ROOT`, the stated assumption: the forearm
upright along the image's up axis, the signer facing the camera) and the joints absorb the palm's
orientation. What stays free is a world scale and offset and an image scale and offset:

    minimise  sum  w_img^2 |D (s_i P_xy(x(q)) + t_i - m_xy)|^2               image landmarks
            + sum  |W D (s_w x(q) + t_w - m_world)|^2                        world landmarks
            + w_prior^2 |q - q_prev|^2                                       temporal prior (video)
    over q (the hand's joints, within its limits), s_w, t_w, s_i, t_i,

x(q) = CAMERA_TO_ROOT^T times the hand's landmarks (`HandKinematics.landmarks`), in MediaPipe's
camera axes. Weights, the knuckle allowance D and the prior are `fit.FitConfig`'s, as for
`paper15`. Solved by `scipy.optimize.least_squares` (trust-region reflective, bounded) on an
analytic Jacobian of the tree's forward kinematics (revolute joint j moves landmark k, below it,
by axis_j x (x_k - origin_j)). A video is fitted frame by frame, each frame started from the
previous solution; an image, or the first frame after a gap, starts from the wrist and forearm
angles that turn the model's palm onto the observed one (`wrist_start`) and the vector method's
finger flexion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.optimize import least_squares

from sila_core.errors import ConfigError
from sila_core.extraction.angles import NUM_LANDMARKS, angles_from_landmarks
from sila_core.extraction.fit import _PALM, FitConfig, _similarity, residual_weights, right_handed, warm_started
from sila_core.model.kinematics import HandKinematics

# MediaPipe's camera axes (image and world landmarks alike: x to the image's right, y down, z away
# from the camera) to the hand's root frame (x toward the thumb of a right hand facing the camera,
# y away from the camera, z up): p_root = CAMERA_TO_ROOT @ p_camera. Rows: root x = camera x,
# root y = camera z, root z = -camera y. A proper rotation (det +1). At zero angles the model's palm
# faces -y, the camera, with its thumb at +x: on the image's right, as a right hand held up palm
# out shows it to a camera in front of the signer.
CAMERA_TO_ROOT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
# The joints that turn the palm, in the chain's order from the root, and their axes.
WRIST_JOINTS = ("forearm_rot", "wrist_flex", "wrist_dev")
_WRIST_AXES = ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def _hat(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


class TreeSkeleton:
    """A hand model's 21 landmarks in MediaPipe's camera axes and their Jacobian in its joints.

    The same tree as `HandKinematics` (its URDF, parent before child), with the root rotated by
    CAMERA_TO_ROOT^T; `points` equals `CAMERA_TO_ROOT.T @ HandKinematics.landmarks(q)`.
    """

    def __init__(self, hand: str) -> None:
        kin = HandKinematics(hand=hand)
        spec = kin.hand
        if spec.coupled or spec.absent_fingers:
            # A human's 21 landmarks fitted to a placeholder finger, or angles fitted to a joint
            # that follows another, would be wrong; nor has such a hand the wrist this fit needs.
            raise ConfigError(f"hand model {hand!r}: coupled joints or an absent finger, which this fit does not handle")
        self.hand = spec.name
        self.num_joints = spec.num_joints
        self.lower, self.upper = np.array(spec.lower, dtype=np.float64), np.array(spec.upper, dtype=np.float64)
        links = {kin._root: 0}
        self._steps: list[tuple[int, np.ndarray, np.ndarray, int]] = []  # parent, rotation, translation, joint (-1)
        axes = []
        for s in kin._specs:
            links[s.child] = len(links)
            j = -1
            if s.axis is not None:
                j = spec.joint_names.index(s.name)
                axes.append((j, s.axis))
            self._steps.append((links[s.parent], s.rotation, s.translation, j))
        order = sorted(axes)
        self._axes = np.array([a for _, a in order])  # (n, 3) local axes, joint order
        self._k = np.array([_hat(a) for a in self._axes])  # (n, 3, 3)
        self._k2 = self._k @ self._k
        self._joint_link = np.zeros(self.num_joints, dtype=int)  # the child link of each joint
        for i, (_, _, _, j) in enumerate(self._steps):
            if j >= 0:
                self._joint_link[j] = i + 1
        self._lm_links = np.array([links[link] for link, _ in spec.landmarks])
        self._lm_offsets = np.array([off for _, off in spec.landmarks], dtype=np.float64)
        # moves[k, j]: joint j lies on the path from the root to landmark k's link.
        parents = {i + 1: p for i, (p, _, _, _) in enumerate(self._steps)}
        joint_of_link = {i + 1: j for i, (_, _, _, j) in enumerate(self._steps) if j >= 0}
        self._moves = np.zeros((NUM_LANDMARKS, self.num_joints))
        for k, link in enumerate(self._lm_links):
            while link != 0:
                if link in joint_of_link:
                    self._moves[k, joint_of_link[link]] = 1.0
                link = parents[link]
        # Links by depth: each level's links computed in one batched step from their parents'.
        depth = [0] * (len(self._steps) + 1)
        for i, (parent, _, _, _) in enumerate(self._steps, start=1):
            depth[i] = depth[parent] + 1
        self._levels = []
        for d in range(1, max(depth) + 1):
            idx = np.array([i for i in range(1, len(depth)) if depth[i] == d])
            self._levels.append((idx, np.array([self._steps[i - 1][0] for i in idx])))
        self._r0 = np.array([np.eye(3)] + [st[1] for st in self._steps])  # (L, 3, 3), link 0 the root
        self._t0 = np.array([np.zeros(3)] + [st[2] for st in self._steps])  # (L, 3)
        self.wrist = tuple(spec.joint_names.index(n) if n in spec.joint_names else -1 for n in WRIST_JOINTS)
        if -1 in self.wrist or any(
            not np.allclose(self._axes[j], a) for j, a in zip(self.wrist, _WRIST_AXES, strict=True)
        ):
            raise ConfigError(f"hand model {hand!r}: no forearm rotation about z, wrist flexion about x and "
                              f"deviation about y ({', '.join(WRIST_JOINTS)}), which this fit needs")

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every link's rotation (B, L, 3, 3) and origin (B, L, 3), camera axes, for angles q (B, n)."""
        q = np.asarray(q, dtype=np.float64)
        s, c = np.sin(q)[..., None, None], np.cos(q)[..., None, None]
        b = q.shape[0]
        # Each link's rotation relative to its parent: the fixed origin rotation, then its joint's.
        local = np.broadcast_to(self._r0, (b, *self._r0.shape)).copy()
        local[:, self._joint_link] = self._r0[self._joint_link] @ (np.eye(3) + s * self._k + (1 - c) * self._k2)
        rot = np.empty_like(local)
        pos = np.empty((b, local.shape[1], 3))
        rot[:, 0], pos[:, 0] = CAMERA_TO_ROOT.T, 0.0
        for idx, parent in self._levels:
            rp = rot[:, parent]
            pos[:, idx] = pos[:, parent] + (rp @ self._t0[idx][..., None])[..., 0]
            rot[:, idx] = rp @ local[:, idx]
        return rot, pos

    def points_batch(self, q: np.ndarray) -> np.ndarray:
        """(B, 21, 3) landmarks (camera axes) for angles q (B, n)."""
        rot, pos = self.forward(q)
        return pos[:, self._lm_links] + np.einsum("bkij,kj->bki", rot[:, self._lm_links], self._lm_offsets)

    def points_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(21, 3) landmarks (camera axes, metres) and (21, 3, n) d landmark / d joint."""
        rot, pos = self.forward(np.asarray(q, dtype=np.float64)[None])
        rot, pos = rot[0], pos[0]
        pts = pos[self._lm_links] + np.einsum("kab,kb->ka", rot[self._lm_links], self._lm_offsets)
        # A joint's axis in the camera frame (its child's rotation leaves its own axis unchanged).
        axes = np.einsum("jab,jb->ja", rot[self._joint_link], self._axes)  # (n, 3)
        origins = pos[self._joint_link]  # (n, 3)
        jac = np.cross(axes[None, :, :], pts[:, None, :] - origins[None, :, :]) * self._moves[..., None]
        return pts, jac.transpose(0, 2, 1)

    def points(self, q: np.ndarray) -> np.ndarray:
        return self.points_and_jacobian(q)[0]

    def wrist_start(self, world: np.ndarray) -> np.ndarray:
        """Wrist and forearm angles (within limits) that best turn the model's palm (wrist, thumb CMC,
        knuckles; rigid on the palm) onto the observed one, world (21, 3) in camera axes; the other
        joints 0. The palm's rotation R = Rz(forearm_rot) Rx(wrist_flex) Ry(wrist_dev) (URDF chain)."""
        q = np.zeros(self.num_joints)
        model = self.points(q)[list(_PALM)] @ CAMERA_TO_ROOT.T  # root frame
        target = np.asarray(world, dtype=np.float64)[list(_PALM)] @ CAMERA_TO_ROOT.T
        r, _, _ = _similarity(model, target)
        flex = math.asin(float(np.clip(r[2, 1], -1.0, 1.0)))
        rot = math.atan2(-r[0, 1], r[1, 1])
        dev = math.atan2(-r[2, 0], r[2, 2])
        q[list(self.wrist)] = (rot, flex, dev)
        return np.clip(q, self.lower, self.upper)


@cache
def tree_skeleton(hand: str) -> TreeSkeleton:
    return TreeSkeleton(hand)


# Parameters: q (n) | s_w | t_w (3) | s_i | t_i (2)
NUM_FREE = 7


@dataclass(frozen=True)
class TreeFit:
    angles: np.ndarray  # (n,)
    params: np.ndarray  # (n + 7,) the whole solution, the next frame's start
    cost: float
    evaluations: int


def _split(p: np.ndarray, n: int) -> tuple[np.ndarray, float, np.ndarray, float, np.ndarray]:
    return p[:n], p[n], p[n + 1 : n + 4], p[n + 4], p[n + 5 : n + 7]


def fitted_landmarks(sk: TreeSkeleton, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The fitted hand's world (21, 3) and image (21, 2) landmarks for a solution's parameters."""
    q, sw, tw, si, ti = _split(params, sk.num_joints)
    x = sk.points(q)
    return sw * x + tw, si * x[:, :2] + ti


def initial_tree_params(sk: TreeSkeleton, world: np.ndarray, image_xy: np.ndarray) -> np.ndarray:
    """A start for one frame (camera axes, right-hand geometry): the palm's orientation from the
    wrist joints (`wrist_start`), each finger's MCP, PIP, DIP flexion from the vector method, the thumb
    at 0; scales and offsets by linear least squares."""
    q = sk.wrist_start(world)
    names = _joint_names(sk.hand)
    vec = angles_from_landmarks(world)  # paper15's 15 angles: thumb, index..pinky x mcp, pip, dip
    for f, finger in enumerate(("index", "middle", "ring", "pinky"), start=1):
        for k, joint in enumerate(("mcp", "pip", "dip")):
            name = f"{finger}_{joint}"
            if name in names:
                q[names.index(name)] = vec[3 * f + k]
    q = _thumb_start(sk, np.clip(q, sk.lower, sk.upper), world)
    return _with_scales(sk, q, world, image_xy)


THUMB_JOINTS = ("thumb_cmc_abd", "thumb_cmc_flex", "thumb_mcp", "thumb_ip")
_THUMB_GRID = (7, 8, 3, 4)  # values per thumb joint, evenly over its range
_THUMB = [2, 3, 4]  # thumb MCP, IP, tip: the landmarks its joints move (CMC sits on the palm)


def _thumb_start(sk: TreeSkeleton, q: np.ndarray, world: np.ndarray) -> np.ndarray:
    """q with the thumb's joints set to the point of a grid over their ranges whose thumb landmarks
    best match the observed ones (the palm placed by scale and offset on its landmarks). Started
    from 0, the thumb's four joints often stop in a local minimum (opposition against abduction)."""
    names = _joint_names(sk.hand)
    if not all(n in names for n in THUMB_JOINTS):
        return q
    idx = [names.index(n) for n in THUMB_JOINTS]
    axes = [np.linspace(sk.lower[j], sk.upper[j], k) for j, k in zip(idx, _THUMB_GRID, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(idx))
    cand = np.repeat(q[None], len(grid), axis=0)
    cand[:, idx] = grid
    palm = list(_PALM)
    x0 = sk.points(q)[palm]
    a, b = x0 - x0.mean(axis=0), world[palm] - world[palm].mean(axis=0)
    scale = max(float((a * b).sum() / max((a**2).sum(), 1e-12)), 1e-3)
    offset = world[palm].mean(axis=0) - scale * x0.mean(axis=0)
    pts = scale * sk.points_batch(cand)[:, _THUMB] + offset
    err = ((pts - world[_THUMB]) ** 2).sum(axis=(1, 2))
    return cand[int(np.argmin(err))]


@cache
def _joint_names(hand: str) -> tuple[str, ...]:
    return HandKinematics(hand=hand).hand.joint_names


def _with_scales(sk: TreeSkeleton, q: np.ndarray, world: np.ndarray, image_xy: np.ndarray) -> np.ndarray:
    x = sk.points(q)

    def scale_offset(a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
        ac, bc = a - a.mean(axis=0), b - b.mean(axis=0)
        s = max(float((ac * bc).sum() / max((ac**2).sum(), 1e-12)), 1e-3)
        return s, b.mean(axis=0) - s * a.mean(axis=0)

    sw, tw = scale_offset(x, world)
    si, ti = scale_offset(x[:, :2], image_xy)
    return np.concatenate([q, [sw], tw, [si], ti])


def fit_tree_frame(
    sk: TreeSkeleton,
    world: np.ndarray,
    image_xy: np.ndarray,
    start: np.ndarray,
    config: FitConfig = FitConfig(),
    prior: np.ndarray | None = None,
) -> TreeFit:
    """Fit one frame (right-hand geometry, camera axes). world (21, 3) metres; image_xy (21, 2) in
    units equal on both axes; start (n + 7,) parameters; prior (n,) angles to stay near, or None."""
    n = sk.num_joints
    start = np.asarray(start, dtype=np.float64)
    w = residual_weights(config, start[n], start[n + 4], prior is not None)
    w_img, w_world, w_prior, rel_i, rel_w = w.image, w.world, w.prior, w.image_relative, w.world_relative
    n_lm = NUM_LANDMARKS
    n_res = 5 * n_lm + (n if w_prior else 0)
    cache_: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def fk(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = p[:n].tobytes()
        if key not in cache_:
            cache_.clear()
            cache_[key] = sk.points_and_jacobian(p[:n])
        return cache_[key]

    def fun(p: np.ndarray) -> np.ndarray:
        x, _ = fk(p)
        q, sw, tw, si, ti = _split(p, n)
        res = np.empty(n_res)
        res[: 2 * n_lm] = (w_img * (rel_i @ (si * x[:, :2] + ti - image_xy))).reshape(-1)
        res[2 * n_lm : 5 * n_lm] = ((rel_w @ (sw * x + tw - world)) * w_world).reshape(-1)
        if w_prior:
            res[5 * n_lm :] = w_prior * (q - prior)
        return res

    def jac(p: np.ndarray) -> np.ndarray:
        x, dx = fk(p)
        _, sw, _, si, _ = _split(p, n)
        j = np.zeros((n_res, n + NUM_FREE))
        ji = np.zeros((n_lm, 2, n + NUM_FREE))
        ji[..., :n] = si * dx[:, :2]
        ji[..., n + 4] = x[:, :2]
        ji[:, 0, n + 5], ji[:, 1, n + 6] = 1.0, 1.0
        j[: 2 * n_lm] = w_img * np.einsum("mk,kap->map", rel_i, ji).reshape(-1, n + NUM_FREE)
        jw = np.zeros((n_lm, 3, n + NUM_FREE))
        jw[..., :n] = sw * dx
        jw[..., n] = x
        jw[:, 0, n + 1], jw[:, 1, n + 2], jw[:, 2, n + 3] = 1.0, 1.0, 1.0
        jw = np.einsum("mk,kap->map", rel_w, jw) * w_world[None, :, None]
        j[2 * n_lm : 5 * n_lm] = jw.reshape(-1, n + NUM_FREE)
        if w_prior:
            j[5 * n_lm :, :n] = w_prior * np.eye(n)
        return j

    lower = np.concatenate([sk.lower, [1e-6], np.full(3, -np.inf), [1e-6], np.full(2, -np.inf)])
    upper = np.concatenate([sk.upper, np.full(NUM_FREE, np.inf)])
    # least_squares needs a start strictly inside the bounds.
    span = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    x0 = np.clip(start, lower + 1e-9 * span, upper - 1e-9 * span)
    sol = least_squares(fun, x0, jac=jac, bounds=(lower, upper), method="trf", x_scale="jac",
                        ftol=1e-8, xtol=1e-8, gtol=1e-8, max_nfev=config.max_iterations * 4)
    p = sol.x
    return TreeFit(np.clip(p[:n], sk.lower, sk.upper), p, float(sol.cost), int(sol.nfev))


@dataclass(frozen=True)
class TreeSeries:
    """angles (T, n), NaN rows where a landmark is missing; fits: each frame's `TreeFit` (or None)."""

    angles: np.ndarray
    fits: list[TreeFit | None]


def fit_tree_series(
    hand: str,
    world: np.ndarray,
    image_xy: np.ndarray,
    right: bool = True,
    config: FitConfig = FitConfig(),
    sequential: bool = True,
) -> TreeSeries:
    """Hand model `hand` fitted to (T, 21, 3) world and (T, 21, 2) image landmarks in MediaPipe's
    camera axes (NaN rows give NaN). sequential: a video (warm start and prior from the previous
    detected frame); False: independent images."""
    sk = tree_skeleton(hand)
    world, image_xy = right_handed(world, image_xy, right)
    fits: list[TreeFit | None] = warm_started(
        world, image_xy, sequential,
        lambda i: initial_tree_params(sk, world[i], image_xy[i]),
        lambda i, start, prior: fit_tree_frame(sk, world[i], image_xy[i], start, config, prior),
    )
    angles = np.full((world.shape[0], sk.num_joints), np.nan)
    for i, f in enumerate(fits):
        if f is not None:
            angles[i] = f.angles
    return TreeSeries(angles, fits)
