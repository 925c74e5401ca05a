"""Training on a distribution of motions instead of one: words, random letter strings and random
curves at random rates, a new one every episode.

A policy trained this way, on inputs that do not identify the motion (`tracking_no_phase`), is
one policy for every word: it never sees which word it is spelling, only what it must track.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from sila_core.errors import ConfigError, reject_unknown_keys
from sila_core.motion import ReferenceMotion, random_motion
from sila_core.motion.alphabet import ALPHABET
from sila_core.motion.wordlist import TRAINING
from sila_core.motion.words import SpellingConfig, compose

_CHARS = tuple(ALPHABET)


@dataclass(frozen=True)
class MotionMix:
    """What each training episode imitates, drawn afresh at every reset."""

    words: float = 0.5  # weight of words from the training word list (never the held-out ones)
    strings: float = 0.3  # weight of random strings of letters and digits
    curves: float = 0.2  # weight of smooth random curves (`random_motion`)
    rate_low: float = 2.0  # letters per second, drawn uniformly
    rate_high: float = 8.0
    string_length: tuple[int, int] = (2, 8)

    def __post_init__(self) -> None:
        weights = (self.words, self.strings, self.curves)
        if any(isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0 for w in weights) \
                or sum(weights) <= 0:
            raise ConfigError(f"motion_mix weights: {weights}, expected finite numbers >= 0, not all 0")
        if not (0.1 <= self.rate_low <= self.rate_high <= 20):
            raise ConfigError(f"motion_mix rates: {self.rate_low}-{self.rate_high}, expected 0.1 <= low <= high <= 20")
        lo, hi = (tuple(self.string_length) + (0, 0))[:2]
        if not (isinstance(lo, int) and isinstance(hi, int) and 1 <= lo <= hi <= 64):
            raise ConfigError(f"motion_mix string_length: {self.string_length!r}, expected [low, high] with 1 <= low <= high <= 64")
        object.__setattr__(self, "string_length", (lo, hi))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["string_length"] = list(self.string_length)
        return d

    @classmethod
    def from_dict(cls, data: Any) -> MotionMix:
        if isinstance(data, MotionMix):
            return data
        if not isinstance(data, dict):
            raise ConfigError(f"motion_mix: {type(data).__name__}, expected a mapping or null")
        reject_unknown_keys("motion_mix", data, cls)
        data = dict(data)
        if isinstance(data.get("string_length"), list):
            data["string_length"] = tuple(data["string_length"])
        return cls(**data)

    def sample(self, rng: np.random.Generator, hand: str = "paper15") -> ReferenceMotion:
        p = np.array([self.words, self.strings, self.curves], dtype=np.float64)
        kind = int(rng.choice(3, p=p / p.sum()))
        if kind == 2:
            return random_motion(int(rng.integers(2**31)), hand=hand)
        if kind == 0:
            text = str(TRAINING[int(rng.integers(len(TRAINING)))])
        else:
            n = int(rng.integers(self.string_length[0], self.string_length[1] + 1))
            text = "".join(_CHARS[int(i)] for i in rng.integers(len(_CHARS), size=n))
        return compose(text, SpellingConfig(rate=float(rng.uniform(self.rate_low, self.rate_high))), hand)


class MotionResampler(gym.Wrapper):
    """Gives the wrapped ImitationEnv a new motion from `mix` at every reset, and ends an episode
    of a non-looping motion when the motion ends (its open-hand tail teaches nothing)."""

    def __init__(self, env: gym.Env, mix: MotionMix) -> None:
        super().__init__(env)
        self.mix = mix
        self._rng = np.random.default_rng(0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        if seed is not None:
            self._rng = np.random.default_rng([seed, 0x5117A])
        base = self.env.unwrapped
        base.motion = self.mix.sample(self._rng, base.hand.name)
        return self.env.reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        base = self.env.unwrapped
        if not base.motion.loop and base.time >= base.motion.duration:
            truncated = not terminated
        return obs, reward, terminated, truncated, info
