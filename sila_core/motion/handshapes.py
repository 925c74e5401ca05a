"""What the manual alphabets of every hand share (`alphabet` on `paper15`, `alphabet_human23`,
`alphabet_robots`): the source of their handshapes, the fingertips' names, the look-up of a
character and the path of a movement letter (J, Z) through its key poses."""

from __future__ import annotations

import numpy as np

from sila_core.errors import ConfigError

ASL_SOURCE = "ASL University (Lifeprint), American manual alphabet and numbers 0-10 charts"
TIP_NAMES = ("thumb", "index", "middle", "ring", "pinky")


def lookup(table: dict, char: str):  # noqa: ANN201
    """The entry of `table` (a letter's or digit's) for `char`, in either case."""
    key = char.upper()
    if key not in table:
        raise ConfigError(f"character {char!r} has no handshape, expected a letter A-Z or a digit 0-9")
    return table[key]


def min_jerk(u: np.ndarray) -> np.ndarray:
    """The minimum-jerk profile 10u^3 - 15u^4 + 6u^5: zero velocity and acceleration at both ends."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (u * (u * 6.0 - 15.0) + 10.0)


def key_poses(angles: np.ndarray, joints: tuple[int, ...], waypoints) -> np.ndarray:  # noqa: ANN001 ((K, len(joints)) radians)
    """(K + 1, n) key poses of a movement letter: the held pose `angles`, then the same pose with
    `joints` (its wrist's) at each of `waypoints`."""
    keys = np.repeat(np.asarray(angles, dtype=np.float64)[None], len(waypoints) + 1, axis=0)
    keys[1:, list(joints)] = waypoints
    return keys


def key_path(keys: np.ndarray, frames: int) -> np.ndarray:
    """(frames, n) poses through (K, n) key poses, a minimum-jerk stroke per segment, equal times:
    how a movement letter moves during its hold (the word composer moves between the same keys)."""
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 2:
        raise ConfigError(f"frames: {frames!r}, expected an integer >= 2")
    keys = np.asarray(keys, dtype=np.float64)
    s = np.linspace(0.0, len(keys) - 1, frames)
    seg = np.minimum(s.astype(int), len(keys) - 2)
    w = min_jerk(s - seg)[:, None]
    return keys[seg] + w * (keys[seg + 1] - keys[seg])
