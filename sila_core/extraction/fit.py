"""Model-fitted angles: the SiLa hand fitted to each frame's landmarks by bounded least squares.

The vector method (`angles.angles_from_landmarks`) reads each joint from two noisy bone
vectors. This fit instead poses the SiLa hand itself, through its own forward kinematics
(`kinematics.FingerChains`: each finger a fixed base and three joints about one axis), so bone
lengths, the single joint axes and the limits [0, 2] all constrain the answer:

    minimise  sum  w_img^2 |s_i P_xy(R x(q)) + t_i - m_xy|^2            image landmarks
            + sum  |W (s_w R x(q) + t_w - m_world)|^2                   world landmarks,
                                                                         W = diag(w_xy, w_xy, w_z)
            + w_prior^2 |q - q_prev|^2                                  temporal prior (video)
    over q (15 angles, bounded to the joint limits), R (palm rotation), s_w, t_w, s_i, t_i,

by a bounded Levenberg-Marquardt (Gauss-Newton with damping) on an analytic Jacobian: a joint
at a limit whose gradient pushes it outwards is held there for the step, the others move, and
the step is clipped to the limits (numpy only; SciPy is not a dependency of SiLa). Image
landmarks (normalised x, y, x multiplied by width / height) constrain the hand's outline
precisely; MediaPipe's world landmarks give metric depth, which is its least accurate
coordinate, hence its own (lower) weight. Each residual is divided by the noise it is expected
to carry (`FitConfig`), so the weights are inverse standard deviations. A video is fitted frame
by frame, each frame started from the previous solution.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from sila_core.errors import ConfigError
from sila_core.extraction.angles import NUM_LANDMARKS, angles_from_landmarks, mirror
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS
from sila_core.model.kinematics import FingerChains

METHODS = ("fit", "vectors")


@dataclass(frozen=True)
class FitConfig:
    """Noise each residual is expected to carry (its weight is 1 / that), and the prior.

    image_noise_m: image-plane landmark noise, expressed in metres on the hand (the image
    residual is converted with the hand's own scale, world metres per image unit).
    world_xy_noise_m, world_z_noise_m: MediaPipe world landmarks; depth is the noisiest.
    knuckle_offset_m: how far a real hand's finger bases (knuckles, thumb CMC) may sit from the
    model's; 0 treats the model's palm as exact (its own skeleton, the synthetic round trip).
    prior_rad: how far a joint is expected to move between video frames (temporal prior);
    0 turns the prior off.
    max_iterations: Gauss-Newton steps per frame (the fit starts close: the previous frame or
    the vector method's angles); it stops earlier once the cost improves by less than 1e-6.
    """

    image_noise_m: float = 0.002
    world_xy_noise_m: float = 0.004
    world_z_noise_m: float = 0.012
    knuckle_offset_m: float = 0.008
    prior_rad: float = 0.3
    max_iterations: int = 30

    def __post_init__(self) -> None:
        for name in ("image_noise_m", "world_xy_noise_m", "world_z_noise_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ConfigError(f"FitConfig.{name} = {v!r}, expected metres > 0")
        k = self.knuckle_offset_m
        if not (isinstance(k, int | float) and math.isfinite(k) and k >= 0):
            raise ConfigError(f"FitConfig.knuckle_offset_m = {k!r}, expected metres >= 0")
        if not (isinstance(self.prior_rad, int | float) and math.isfinite(self.prior_rad) and self.prior_rad >= 0):
            raise ConfigError(f"FitConfig.prior_rad = {self.prior_rad!r}, expected radians >= 0")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ConfigError(f"FitConfig.max_iterations = {self.max_iterations!r}, expected an integer >= 1")

    def describe(self) -> str:
        return (
            f"least-squares fit of the SiLa hand (forward kinematics, joint limits): image noise "
            f"{self.image_noise_m * 1e3:g} mm, world {self.world_xy_noise_m * 1e3:g} mm (x, y) and "
            f"{self.world_z_noise_m * 1e3:g} mm (depth), knuckle offset {self.knuckle_offset_m * 1e3:g} mm, prior {self.prior_rad:g} rad/frame"
        )


class HandSkeleton:
    """The SiLa hand's 21 landmarks (MediaPipe's layout, palm frame) and their derivatives.

    Landmark 0 is the palm origin (the wrist); each finger's four are its three joints and tip.
    """

    def __init__(self) -> None:
        ch = FingerChains()
        self.base = ch.base_translation  # (5, 3)
        self.col_y, self.col_z, self.lengths = ch.col_y, ch.col_z, ch.lengths

    def points(self, q: np.ndarray) -> np.ndarray:
        return self.points_and_jacobian(q)[0]

    def points_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(21, 3) landmarks and (21, 3, 15) d landmark / d angle."""
        q = np.asarray(q, dtype=np.float64).reshape(5, 3)
        phi = np.cumsum(q, axis=1)  # (5, 3) absolute angle of segment k
        c, s = np.cos(phi), np.sin(phi)
        # Segment k's vector: L_k (cos phi_k col_z - sin phi_k col_y); its derivative in phi_k:
        # L_k (-sin phi_k col_z - cos phi_k col_y).
        seg = self.lengths[..., None] * (c[..., None] * self.col_z[:, None] - s[..., None] * self.col_y[:, None])
        dseg = self.lengths[..., None] * (-s[..., None] * self.col_z[:, None] - c[..., None] * self.col_y[:, None])
        pts = np.zeros((NUM_LANDMARKS, 3))
        jac = np.zeros((NUM_LANDMARKS, 3, NUM_JOINTS))
        for f in range(5):
            p = self.base[f]
            pts[1 + 4 * f] = p
            for k in range(3):
                p = p + seg[f, k]
                pts[2 + 4 * f + k] = p
            # Point m (joint m+1 or the tip) depends on joint j <= m through segments j..m.
            for m in range(3):
                for j in range(m + 1):
                    jac[2 + 4 * f + m, :, 3 * f + j] = dseg[f, j : m + 1].sum(axis=0)
        return pts, jac


@cache
def skeleton() -> HandSkeleton:
    return HandSkeleton()


def _hat(v: np.ndarray) -> np.ndarray:
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], -2)


def rotation(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector (Rodrigues)."""
    theta = float(np.linalg.norm(w))
    k = _hat(w)
    if theta < 1e-9:
        return np.eye(3) + k
    return np.eye(3) + math.sin(theta) / theta * k + (1 - math.cos(theta)) / theta**2 * (k @ k)


def _right_jacobian(w: np.ndarray) -> np.ndarray:
    """J_r(w): d(R(w) v)/dw = -R(w) [v]x J_r(w)."""
    theta = float(np.linalg.norm(w))
    k = _hat(w)
    if theta < 1e-6:
        return np.eye(3) - 0.5 * k
    return np.eye(3) - (1 - math.cos(theta)) / theta**2 * k + (theta - math.sin(theta)) / theta**3 * (k @ k)


def _log_rotation(r: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix."""
    cos = np.clip((np.trace(r) - 1) / 2, -1.0, 1.0)
    theta = math.acos(cos)
    if theta < 1e-9:
        return np.zeros(3)
    if theta > math.pi - 1e-6:
        # Near pi: the axis from the symmetric part.
        m = (r + np.eye(3)) / 2
        axis = m[int(np.argmax(np.diag(m)))]
        return theta * axis / np.linalg.norm(axis)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return theta * v / (2 * math.sin(theta))


def _similarity(model: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Umeyama: R, s, t minimising |s R model + t - target|^2 (rotation without reflection)."""
    mc, tc = model.mean(axis=0), target.mean(axis=0)
    a, b = model - mc, target - tc
    u, sig, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    r = u @ np.diag([1.0, 1.0, d]) @ vt
    s = float((sig * np.array([1.0, 1.0, d])).sum() / max((a**2).sum(), 1e-12))
    return r, s, tc - s * r @ mc


# The palm: the wrist and every finger's base (thumb CMC, knuckles). Real knuckles do not sit
# where the model's do (their arc differs from hand to hand, and SiLa's fingers cannot spread).
# A finger's other landmarks are compared after taking off beta times its base's misfit, with
# beta = k^2 / (k^2 + noise^2), k = FitConfig.knuckle_offset_m: the share of a base misfit that
# is the knuckle's real offset rather than noise, as a finger shares its base's offset. So the fit
# reads each finger's bend from its own shape instead of bending it to reach a misplaced knuckle;
# with k = 0 (the model's own skeleton) every landmark counts where it is.
_PALM = (0, 1, 5, 9, 13, 17)


def _relative(beta: float) -> np.ndarray:
    """(21, 21) D: D @ E = palm misfits as they are, finger misfits less beta x their base's."""
    d = np.eye(NUM_LANDMARKS)
    for base in _PALM[1:]:
        for k in (1, 2, 3):
            d[base + k, base] = -beta
    return d


@dataclass(frozen=True)
class ResidualWeights:
    """One frame's residual weights (`FitConfig`'s noise figures inverted), shared by every hand's fit.

    image: image residual weight, per image unit (image units -> metres on the hand, fixed for the
    frame from the start's scales, then / image noise); world (3,): per metre in x, y, depth;
    prior: per radian, 0 without a prior; image_relative, world_relative (21, 21): `_relative`.
    """

    image: float
    world: np.ndarray
    prior: float
    image_relative: np.ndarray
    world_relative: np.ndarray


def residual_weights(config: FitConfig, world_scale: float, image_scale: float, has_prior: bool) -> ResidualWeights:
    to_m = float(world_scale / image_scale) if image_scale > 0 else 1.0
    k2 = config.knuckle_offset_m**2
    return ResidualWeights(
        image=to_m / config.image_noise_m,
        world=np.array([1 / config.world_xy_noise_m, 1 / config.world_xy_noise_m, 1 / config.world_z_noise_m]),
        prior=1.0 / config.prior_rad if (has_prior and config.prior_rad > 0) else 0.0,
        image_relative=_relative(k2 / (k2 + config.image_noise_m**2)),
        world_relative=_relative(k2 / (k2 + config.world_xy_noise_m**2)),
    )


# Parameter layout: q (15) | w (3, rotation vector) | s_w | t_w (3) | s_i | t_i (2)
_Q, _W, _SW, _TW, _SI, _TI = slice(0, 15), slice(15, 18), 18, slice(19, 22), 22, slice(23, 25)
NUM_PARAMS = 25


@dataclass(frozen=True)
class FrameFit:
    angles: np.ndarray  # (15,)
    params: np.ndarray  # (25,) the whole solution, the next frame's start
    cost: float


def initial_params(world: np.ndarray, image_xy: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """A start: angles q0, pose and world scale by Umeyama on the world landmarks, image scale
    and offset by least squares on the rotated model's x, y."""
    sk = skeleton()
    x = sk.points(q0)
    r, s, t = _similarity(x, world)
    rx = x @ r.T
    a = np.column_stack([rx[:, :2].reshape(-1), np.tile(np.eye(2), (NUM_LANDMARKS, 1))])
    si, tx, ty = np.linalg.lstsq(a, image_xy.reshape(-1), rcond=None)[0]
    p = np.zeros(NUM_PARAMS)
    p[_Q], p[_W], p[_SW], p[_TW], p[_SI], p[_TI] = q0, _log_rotation(r), s, t, si, (tx, ty)
    return p


def fit_frame(
    world: np.ndarray,
    image_xy: np.ndarray,
    start: np.ndarray,
    config: FitConfig = FitConfig(),
    prior: np.ndarray | None = None,
) -> FrameFit:
    """Fit one frame (right-hand geometry). world (21, 3) metres; image_xy (21, 2) in units
    equal on both axes; start (25,) parameters; prior (15,) angles to stay near, or None."""
    sk = skeleton()
    w = residual_weights(config, start[_SW], start[_SI], prior is not None)
    w_img, w_world, w_prior, rel_i, rel_w = w.image, w.world, w.prior, w.image_relative, w.world_relative
    n_res = NUM_LANDMARKS * 5 + (NUM_JOINTS if w_prior else 0)

    def parts(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        x, dx = sk.points_and_jacobian(p[_Q])
        r = rotation(p[_W])
        return x, dx, r, x @ r.T

    def fun(p: np.ndarray) -> np.ndarray:
        x, _, r, rx = parts(p)
        res = np.empty(n_res)
        res[: 2 * NUM_LANDMARKS] = (w_img * (rel_i @ (p[_SI] * rx[:, :2] + p[_TI] - image_xy))).reshape(-1)
        res[2 * NUM_LANDMARKS : 5 * NUM_LANDMARKS] = ((rel_w @ (p[_SW] * rx + p[_TW] - world)) * w_world).reshape(-1)
        if w_prior:
            res[5 * NUM_LANDMARKS :] = w_prior * (p[_Q] - prior)
        return res

    def jac(p: np.ndarray) -> np.ndarray:
        x, dx, r, rx = parts(p)
        jr = _right_jacobian(p[_W])
        # d(R x)/dw = -R [x]x J_r, per landmark (21, 3, 3); d(R x)/dq = R dx (21, 3, 15).
        drw = -np.einsum("ab,nbc,cd->nad", r, _hat(x), jr)
        drq = np.einsum("ab,nbj->naj", r, dx)
        j = np.zeros((n_res, NUM_PARAMS))
        ji = np.zeros((NUM_LANDMARKS, 2, NUM_PARAMS))
        ji[..., _Q] = p[_SI] * drq[:, :2]
        ji[..., _W] = p[_SI] * drw[:, :2]
        ji[..., _SI] = rx[:, :2]
        ji[:, 0, 23], ji[:, 1, 24] = 1.0, 1.0
        j[: 2 * NUM_LANDMARKS] = w_img * np.einsum("mn,nap->map", rel_i, ji).reshape(-1, NUM_PARAMS)
        jw = np.zeros((NUM_LANDMARKS, 3, NUM_PARAMS))
        jw[..., _Q] = p[_SW] * drq
        jw[..., _W] = p[_SW] * drw
        jw[..., _SW] = rx
        jw[:, 0, 19], jw[:, 1, 20], jw[:, 2, 21] = 1.0, 1.0, 1.0
        jw = np.einsum("mn,nap->map", rel_w, jw)
        j[2 * NUM_LANDMARKS : 5 * NUM_LANDMARKS] = (jw * w_world[None, :, None]).reshape(-1, NUM_PARAMS)
        if w_prior:
            j[5 * NUM_LANDMARKS :, _Q] = w_prior * np.eye(NUM_JOINTS)
        return j

    lower = np.full(NUM_PARAMS, -np.inf)
    upper = np.full(NUM_PARAMS, np.inf)
    lower[_Q], upper[_Q] = JOINT_LOWER, JOINT_UPPER
    lower[_SW] = lower[_SI] = 1e-6
    p = np.clip(np.asarray(start, dtype=np.float64), lower, upper)
    r = fun(p)
    cost = 0.5 * float(r @ r)
    damping = 1e-3
    for _ in range(config.max_iterations):
        j = jac(p)
        g = j.T @ r
        h = j.T @ j
        # Held at a limit: the joint sits on it and descent would push it further out.
        held = ((p <= lower + 1e-12) & (g > 0)) | ((p >= upper - 1e-12) & (g < 0))
        free = ~held
        hf, gf = h[np.ix_(free, free)], g[free]
        improved = False
        while damping < 1e8:
            step = np.zeros(NUM_PARAMS)
            try:
                step[free] = -np.linalg.solve(hf + damping * (np.diag(np.diag(hf)) + 1e-9 * np.eye(hf.shape[0])), gf)
            except np.linalg.LinAlgError:
                damping *= 10
                continue
            trial = np.clip(p + step, lower, upper)
            rt = fun(trial)
            ct = 0.5 * float(rt @ rt)
            if ct < cost:
                improved = True
                gain = cost - ct
                p, r, cost = trial, rt, ct
                damping = max(damping / 3, 1e-9)
                break
            damping *= 4
        if not improved or gain < 1e-6 * max(cost, 1e-12):
            break
    return FrameFit(np.clip(p[_Q], JOINT_LOWER, JOINT_UPPER), p, cost)


def fitted_landmarks(params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The fitted hand's world (21, 3) and image (21, 2) landmarks for a solution's parameters."""
    rx = skeleton().points(params[_Q]) @ rotation(params[_W]).T
    return params[_SW] * rx + params[_TW], params[_SI] * rx[:, :2] + params[_TI]


def right_handed(world: np.ndarray, image_xy: np.ndarray, right: bool) -> tuple[np.ndarray, np.ndarray]:
    """Landmarks as a right hand's: a left hand mirrored in x (world and image)."""
    world = np.asarray(world, dtype=np.float64)
    image_xy = np.asarray(image_xy, dtype=np.float64)
    if not right:
        world, image_xy = mirror(world), image_xy * np.array([-1.0, 1.0])
    return world, image_xy


def warm_started(world: np.ndarray, image_xy: np.ndarray, sequential: bool,
                 start: Callable[[int], np.ndarray], fit: Callable[[int, np.ndarray, np.ndarray | None], Any]) -> list:
    """Each frame's fit, None where a landmark is missing. A frame after a gap (or every frame,
    without `sequential`) starts from `start(i)`; the others from the previous fit's parameters,
    with its angles as the prior. `fit(i, start, prior)` returns an object with both."""
    out: list = []
    prev = None
    for i in range(world.shape[0]):
        if not (np.all(np.isfinite(world[i])) and np.all(np.isfinite(image_xy[i]))):
            prev = None  # a gap: start afresh after it
            out.append(None)
            continue
        if prev is None or not sequential:
            prev = fit(i, start(i), None)
        else:
            prev = fit(i, prev.params, prev.angles)
        out.append(prev)
    return out


def fit_frames(
    world: np.ndarray,
    image_xy: np.ndarray,
    right: bool = True,
    config: FitConfig = FitConfig(),
    sequential: bool = True,
) -> list[FrameFit | None]:
    """Each frame's `FrameFit` (None where a landmark is missing), in right-hand geometry; see
    `fit_series`."""
    world, image_xy = right_handed(world, image_xy, right)
    return warm_started(
        world, image_xy, sequential,
        lambda i: initial_params(world[i], image_xy[i], angles_from_landmarks(world[i])),
        lambda i, start, prior: fit_frame(world[i], image_xy[i], start, config, prior),
    )


def fit_series(
    world: np.ndarray,
    image_xy: np.ndarray,
    right: bool = True,
    config: FitConfig = FitConfig(),
    sequential: bool = True,
) -> np.ndarray:
    """(T, 15) fitted angles for (T, 21, 3) world and (T, 21, 2) image landmarks (NaN rows
    give NaN). sequential: a video (warm start and prior from the previous detected frame);
    False: independent images, each started from its vector-method angles."""
    fits = fit_frames(world, image_xy, right, config, sequential)
    out = np.full((len(fits), NUM_JOINTS), np.nan)
    for i, f in enumerate(fits):
        if f is not None:
            out[i] = f.angles
    return out
