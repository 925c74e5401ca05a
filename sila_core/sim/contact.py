"""Self-contact of the hand: how far its links overlap in a pose, and the nearest pose where they do not.

The simulator is the truth here: distances are PyBullet's, between the URDF's own collision
capsules and palm box, in a private DIRECT client (nothing is stepped). Parent-child pairs never
collide (they share a joint), as in the simulation.

`project` takes any 15 angles to the nearest pose, in joint space, where no two links overlap by
more than `ProjectionConfig.tolerance` and each contact the shape requires is kept: its two
surfaces at most `contact_gap` apart (where the hand cannot make every contact, the nearest pose
without overlap, and `Projection.gaps` says how far apart they stay). It is a small constrained least-squares problem, solved by
SLSQP; pairs far apart in the start pose are left out of it, and any that the solution brings
into overlap are added and the problem solved again. Pairs of fingers whose planes never meet
(`never_touching_pairs`) are left out altogether, as in the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from sila_core.errors import ConfigError
from sila_core.model.hand import FINGERS, SEGMENT_LINKS
from sila_core.model.hands import DEFAULT_HAND_MODEL
from sila_core.sim.hand_sim import HandSim, SimConfig
from sila_core.util.quiet_pybullet import pybullet as p

PALM = "palm"
LINKS: tuple[str, ...] = (PALM, *SEGMENT_LINKS)
_FAR = 0.05  # m: distances are queried up to this; a pair farther apart reads as this


def tip_pair(a: int, b: int) -> tuple[str, str]:
    """The distal links of two fingers (0 thumb .. 4 pinky): the pair whose contact a fingertip
    contact is."""
    return f"{FINGERS[a]}_distal", f"{FINGERS[b]}_distal"


@dataclass(frozen=True)
class ProjectionConfig:
    tolerance: float = 0.5e-3  # m: the deepest overlap a feasible pose may have
    contact_gap: float = 0.5e-3  # m: a kept contact's surfaces are at most this far apart
    watch_distance: float = 0.02  # m: pairs closer than this in the start pose enter the problem
    max_rounds: int = 5

    def __post_init__(self) -> None:
        for name in ("tolerance", "contact_gap", "watch_distance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (0 < v <= _FAR):
                raise ConfigError(f"projection.{name}: {v!r}, expected metres in (0, {_FAR}]")
        if isinstance(self.max_rounds, bool) or not isinstance(self.max_rounds, int) or self.max_rounds < 1:
            raise ConfigError(f"projection.max_rounds: {self.max_rounds!r}, expected an integer >= 1")


@dataclass(frozen=True)
class Projection:
    angles: np.ndarray  # (15,) the feasible pose
    moved: float  # rad: the largest change of one joint
    overlap_before: float  # m: deepest overlap of the input pose
    overlap_after: float  # m: deepest overlap of the result
    contacts: tuple[tuple[str, str], ...] = field(default=())  # the pairs kept in contact
    gaps: tuple[float, ...] = field(default=())  # m: their surface distances in the result


class ContactModel:
    """The hand's collision geometry: a `HandSim` of its own (self-collision on), never stepped."""

    def __init__(self, hand: str = DEFAULT_HAND_MODEL) -> None:
        self._sim = HandSim(SimConfig(self_collision=True, hand_model=hand))
        self._client, self._body = self._sim._client, self._sim.body
        spec = self._sim.hand
        # The links with a contact shape: the palm and the finger segments (LINKS on paper15).
        self.links: tuple[str, ...] = tuple(
            name for name, link in spec.links_by_name.items()
            if link.collides and link.shape in ("box", "segment")
        )
        links = self.links
        self._index = {n: self._sim.link_index[n] for n in links}
        self._lower, self._upper, self._n = np.array(spec.lower), np.array(spec.upper), spec.num_joints
        parent_of = {
            j: p.getJointInfo(self._body, j, physicsClientId=self._client)[16]
            for j in range(p.getNumJoints(self._body, physicsClientId=self._client))
        }
        index = [self._index[n] for n in links]
        apart = set(spec.never_touching)
        self.pairs: tuple[tuple[str, str], ...] = tuple(
            (links[a], links[b])
            for a in range(len(links))
            for b in range(a + 1, len(links))
            if parent_of.get(index[b]) != index[a] and parent_of.get(index[a]) != index[b]
            and (links[a], links[b]) not in apart and (links[b], links[a]) not in apart
        )

    def close(self) -> None:
        self._sim.close()

    def __enter__(self) -> ContactModel:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def distances(self, angles: np.ndarray, pairs: tuple[tuple[str, str], ...]) -> np.ndarray:
        """Signed surface distance (m) of each pair in that pose: negative where they overlap."""
        self._sim.set_pose(angles)
        out = np.full(len(pairs), _FAR)
        for k, (a, b) in enumerate(pairs):
            points = p.getClosestPoints(
                self._body, self._body, _FAR, self._index[a], self._index[b], physicsClientId=self._client
            )
            if points:
                out[k] = min(pt[8] for pt in points)
        return out

    def overlaps(self, angles: np.ndarray) -> list[tuple[float, str, str]]:
        """(depth m, link, link) of every overlapping pair, deepest first."""
        d = self.distances(angles, self.pairs)
        return sorted(((-float(v), *pair) for v, pair in zip(d, self.pairs, strict=True) if v < 0), reverse=True)

    def deepest(self, angles: np.ndarray) -> float:
        """The deepest overlap (m, >= 0) in that pose."""
        return max(0.0, -float(self.distances(angles, self.pairs).min()))

    def project(
        self,
        angles: np.ndarray,
        contacts: tuple[tuple[str, str], ...] = (),
        config: ProjectionConfig | None = None,
        start: np.ndarray | None = None,
    ) -> Projection:
        """The nearest pose (least squares in joint space, within the joint limits) with no overlap
        deeper than the tolerance and each pair in `contacts` touching. Pairs that overlap beyond the
        tolerance in the input are kept as contacts too: they are fingers meant to rest on each
        other, placed too deep. `start`: where the solver begins (the input pose by default), e.g. the
        previous frame's result in a motion."""
        cfg = config or ProjectionConfig()
        q0 = np.asarray(angles, dtype=np.float64)
        if q0.shape != (self._n,) or not np.all(np.isfinite(q0)):
            raise ConfigError(f"angles: expected {self._n} finite numbers, got shape {q0.shape}")
        for pair in contacts:
            if pair not in self.pairs and pair[::-1] not in self.pairs:
                raise ConfigError(f"contact {pair}: expected a pair of non-adjacent links of {', '.join(self.links)}")
        contacts = tuple(pair if pair in self.pairs else pair[::-1] for pair in contacts)
        q0 = np.clip(q0, self._lower, self._upper)
        d0 = self.distances(q0, self.pairs)
        before = max(0.0, -float(d0.min()))
        kept = list(dict.fromkeys([*contacts, *(pr for v, pr in zip(d0, self.pairs, strict=True) if v < -cfg.tolerance)]))
        watched = [pr for v, pr in zip(d0, self.pairs, strict=True) if v < cfg.watch_distance and pr not in kept]

        def feasible(q: np.ndarray) -> bool:
            d = self.distances(q, self.pairs)
            gaps = self.distances(q, tuple(kept))
            return bool(d.min() >= -cfg.tolerance and np.all(gaps <= cfg.contact_gap))

        q = q0
        if not feasible(q0):
            # First with the contacts kept; if the hand cannot make them all, without them.
            for keep in (tuple(kept), ()):
                q = q0 if start is None else np.clip(np.asarray(start, dtype=np.float64), self._lower, self._upper)
                pairs = list(watched) + [pr for pr in kept if pr not in keep]
                for _ in range(cfg.max_rounds):
                    q, solved = self._solve(q0, q, keep, tuple(pairs), cfg)
                    if not solved and keep:
                        break
                    d = self.distances(q, self.pairs)
                    added = [pr for v, pr in zip(d, self.pairs, strict=True)
                             if v < cfg.watch_distance / 4 and pr not in keep and pr not in pairs]
                    pairs += added
                    if not added and d.min() >= -cfg.tolerance and (feasible(q) or not keep):
                        break
                if feasible(q) or (not keep and self.distances(q, self.pairs).min() >= -cfg.tolerance):
                    break
            if self.distances(q, self.pairs).min() < -cfg.tolerance:
                raise ConfigError(f"angles: found no pose within the joint limits without overlap in {cfg.max_rounds} rounds")
        gaps = self.distances(q, tuple(kept))
        return Projection(
            angles=q,
            moved=float(np.abs(q - np.asarray(angles, dtype=np.float64)).max()),
            overlap_before=before,
            overlap_after=self.deepest(q),
            contacts=tuple(kept),
            gaps=tuple(float(g) for g in gaps),
        )

    def _solve(self, q0, start, kept, watched, cfg: ProjectionConfig) -> tuple[np.ndarray, bool]:  # noqa: ANN001
        # Aim inside the tolerance (no overlap at all, contacts at half the gap), so that the
        # solver's own slack and a rounding of the result stay feasible.
        pairs = kept + watched
        n_kept = len(kept)
        step = 1e-5

        def g(q: np.ndarray) -> np.ndarray:
            d = self.distances(q, pairs)
            return np.concatenate([d[:n_kept], 0.5 * cfg.contact_gap - d[:n_kept], d[n_kept:]])

        def g_jac(q: np.ndarray) -> np.ndarray:
            cols = []
            for i in range(self._n):
                e = np.zeros(self._n)
                e[i] = step
                cols.append((g(q + e) - g(q - e)) / (2 * step))
            return np.stack(cols, axis=1)

        result = minimize(
            lambda q: 0.5 * float(np.sum((q - q0) ** 2)),
            start,
            jac=lambda q: q - q0,
            bounds=list(zip(self._lower, self._upper, strict=True)),
            constraints=[{"type": "ineq", "fun": g, "jac": g_jac}],
            method="SLSQP",
            options={"maxiter": 100, "ftol": 1e-12},
        )
        return np.clip(result.x, self._lower, self._upper), bool(result.success)


def project_frames(angles: np.ndarray, config: ProjectionConfig | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Each frame of a (T, 15) motion projected (`ContactModel.project`, contacts = the pairs the
    frame has overlapping); returns the angles and each frame's largest joint change (rad)."""
    frames = np.asarray(angles, dtype=np.float64)
    out = frames.copy()
    moved = np.zeros(len(frames))
    with ContactModel() as model:
        for t, q in enumerate(frames):
            # The previous frame's result is close to this one's: start there.
            start = out[t - 1] if t and moved[t - 1] > 0 else None
            result = model.project(q, config=config, start=start)
            out[t], moved[t] = result.angles, result.moved
    return out, moved
