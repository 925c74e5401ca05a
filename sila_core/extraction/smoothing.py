"""Time-series steps of the extraction: gap filling, One-Euro smoothing, trimming, resampling.

All operate on (T, 15) angle arrays (radians) with frame times in seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sila_core.errors import ConfigError


def _positive(owner: str, name: str, value: float, allow_zero: bool = False) -> None:
    ok = isinstance(value, int | float) and math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        raise ConfigError(f"{owner}.{name} = {value!r}, expected a finite number {'>= 0' if allow_zero else '> 0'}")


@dataclass(frozen=True)
class OneEuroConfig:
    """One-Euro filter (Casiez, Roussel & Vogel, CHI 2012) on joint angles.

    min_cutoff_hz: cutoff when the hand is still (lower = smoother holds, more lag).
    beta: how fast the cutoff rises with speed, per rad/s (higher = less lag in fast moves).
    d_cutoff_hz: cutoff of the speed estimate that drives the adaptation.
    zero_phase: run forwards then backwards. Extraction is offline, so the causal filter's lag
    (which would shift the reference motion late) can be cancelled this way.
    """

    min_cutoff_hz: float = 1.5
    beta: float = 0.3
    d_cutoff_hz: float = 1.0
    zero_phase: bool = True

    def __post_init__(self) -> None:
        _positive("OneEuroConfig", "min_cutoff_hz", self.min_cutoff_hz)
        _positive("OneEuroConfig", "beta", self.beta, allow_zero=True)
        _positive("OneEuroConfig", "d_cutoff_hz", self.d_cutoff_hz)

    def describe(self) -> str:
        return (
            f"one-euro(min_cutoff={self.min_cutoff_hz:g}Hz, beta={self.beta:g}, d_cutoff={self.d_cutoff_hz:g}Hz, "
            f"{'zero-phase' if self.zero_phase else 'causal'})"
        )


def _alpha(cutoff_hz: np.ndarray | float, dt: float) -> np.ndarray | float:
    tau = 1.0 / (2.0 * math.pi * cutoff_hz)
    return 1.0 / (1.0 + tau / dt)


def _one_euro_pass(x: np.ndarray, dt: float, cfg: OneEuroConfig) -> np.ndarray:
    out = np.empty_like(x)
    out[0] = x[0]
    dx_hat = np.zeros(x.shape[1])
    a_d = _alpha(cfg.d_cutoff_hz, dt)
    for i in range(1, x.shape[0]):
        dx = (x[i] - out[i - 1]) / dt
        dx_hat = dx_hat + a_d * (dx - dx_hat)
        a = _alpha(cfg.min_cutoff_hz + cfg.beta * np.abs(dx_hat), dt)
        out[i] = out[i - 1] + a * (x[i] - out[i - 1])
    return out


def one_euro(x: np.ndarray, fps: float, cfg: OneEuroConfig = OneEuroConfig()) -> np.ndarray:
    """Smooth (T, D) samples taken at `fps`; NaN-free input expected."""
    x = np.asarray(x, dtype=np.float64)
    if x.shape[0] < 2:
        return x.copy()
    dt = 1.0 / fps
    y = _one_euro_pass(x, dt, cfg)
    if cfg.zero_phase:
        y = _one_euro_pass(y[::-1], dt, cfg)[::-1]
    return y


def fill_gaps(values: np.ndarray, detected: np.ndarray, max_gap_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """Linearly interpolate runs of missing frames no longer than `max_gap_frames`.

    Returns (filled values, mask of frames that are now valid). Longer runs and the missing
    frames before the first and after the last detection stay invalid (NaN).
    """
    values = np.array(values, dtype=np.float64, copy=True)
    valid = np.asarray(detected, dtype=bool).copy()
    idx = np.flatnonzero(valid)
    if idx.size == 0:
        return values, valid
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        gap = b - a - 1
        if 0 < gap <= max_gap_frames:
            w = (np.arange(1, gap + 1) / (gap + 1))[:, None]
            values[a + 1 : b] = (1 - w) * values[a] + w * values[b]
            valid[a + 1 : b] = True
    return values, valid


def longest_valid_run(valid: np.ndarray) -> tuple[int, int]:
    """[start, stop) of the longest run of True."""
    best, start = (0, 0), None
    for i, v in enumerate(list(valid) + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    return best


@dataclass(frozen=True)
class TrimConfig:
    """Trim to the part where the hand moves.

    A frame moves when its joint speed (mean over joints of |d angle/dt|) exceeds
    `speed_fraction` of a robust peak speed (the 95th percentile); the kept span runs from the
    first to the last moving frame, widened by `margin_s` on each side.
    """

    speed_fraction: float = 0.15
    margin_s: float = 0.2

    def __post_init__(self) -> None:
        _positive("TrimConfig", "speed_fraction", self.speed_fraction)
        if self.speed_fraction >= 1:
            raise ConfigError(f"TrimConfig.speed_fraction = {self.speed_fraction!r}, expected a fraction below 1")
        _positive("TrimConfig", "margin_s", self.margin_s, allow_zero=True)


def moving_span(angles: np.ndarray, fps: float, cfg: TrimConfig = TrimConfig()) -> tuple[int, int]:
    """[start, stop) frames of the moving part (the whole series if nothing stands out)."""
    n = angles.shape[0]
    if n < 3:
        return 0, n
    speed = np.abs(np.diff(angles, axis=0)).mean(axis=1) * fps
    peak = float(np.percentile(speed, 95))
    if peak <= 0:
        return 0, n
    moving = np.flatnonzero(speed > cfg.speed_fraction * peak)
    if moving.size == 0:
        return 0, n
    margin = int(round(cfg.margin_s * fps))
    return max(0, int(moving[0]) - margin), min(n, int(moving[-1]) + 2 + margin)


def resample(angles: np.ndarray, fps_in: float, fps_out: float) -> np.ndarray:
    """Linear resampling of (T, D) from fps_in to exactly fps_out.

    Output frame k is at k / fps_out; the last output frame is the last one within the input's
    duration, so up to one output frame's worth of the end can be dropped.
    """
    n = angles.shape[0]
    duration = (n - 1) / fps_in
    m = max(2, int(math.floor(duration * fps_out + 1e-9)) + 1)
    t_in = np.arange(n) / fps_in
    t_out = np.minimum(np.arange(m) / fps_out, duration)
    return np.column_stack([np.interp(t_out, t_in, angles[:, j]) for j in range(angles.shape[1])])
