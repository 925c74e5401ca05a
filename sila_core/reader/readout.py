"""The letter reader's read-out of held shapes: of real landmarks (extraction) or of a motion's
angles through a model hand (`read`).

The held shapes are the template read-out's (`sila_core.motion.readout.read_motion`: holds found
on the angles), so both readers name the same stretches of a motion. For extracted footage the
reader reads MediaPipe's own landmarks over each hold (the median over its frames), not the
SiLa hand fitted to them: on held-out real photos that is what reads best (docs/results.md).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sila_core.motion.readout import HeldShape
from sila_core.reader.hand import hand_viewer_landmarks
from sila_core.reader.model import HumanReading, LetterReader, default_reader

READERS = ("human", "templates")


@dataclass(frozen=True)
class HumanHeld:
    start_s: float
    end_s: float
    frames: int  # frames (or images) whose landmarks were read; 0 where read from the angles
    reading: HumanReading
    image: str = ""  # the image read, for a folder of images (then the times mean nothing)

    def as_dict(self) -> dict[str, object]:
        r = self.reading
        where = {"image": self.image} if self.image else {"start_s": round(self.start_s, 3), "end_s": round(self.end_s, 3)}
        return {**where, "frames": self.frames,
                "read": r.nearest, "probability": round(r.probability, 3), "runner_up": r.runner_up,
                "runner_up_probability": round(r.runner_up_probability, 3)}


def read_held_angles(held: Sequence[HeldShape], reader: LetterReader | None = None,
                     hand: str = "paper15") -> list[HumanHeld]:
    """Each held pose through the hand model's forward kinematics, as the viewer sees it, read."""
    if not held:
        return []
    poses = np.array([h.angles for h in held])
    readings = (reader or default_reader()).read(hand_viewer_landmarks(poses, hand))
    return [HumanHeld(h.start_s, h.end_s, 0, r) for h, r in zip(held, readings, strict=True)]


def read_landmark_spans(image: np.ndarray, world: np.ndarray, aspect: float | np.ndarray,
                        spans: Sequence[tuple[int, int]], times: Sequence[tuple[float, float]],
                        reader: LetterReader | None = None) -> list[HumanHeld]:
    """Read MediaPipe's landmarks (T, 21, 3), image and world, over each frame span [a, b):
    the median landmarks of its detected frames. aspect: the frames' width / height (one, or
    one per frame). A span without a detected frame is left out."""
    reader = reader or default_reader()
    scale = np.ones((image.shape[0], 1, 3))
    scale[:, 0, 0] = aspect
    image = image * scale
    out = []
    for (a, b), (t0, t1) in zip(spans, times, strict=True):
        seen = ~np.isnan(image[a:b, 0, 0])
        if not seen.any():
            continue
        img = np.median(image[a:b][seen], axis=0)
        wld = np.median(world[a:b][seen], axis=0)
        out.append(HumanHeld(t0, t1, int(seen.sum()), reader.read(img[None], wld[None])[0]))
    return out


def format_human_readout(name: str, held: Sequence[HumanHeld]) -> str:
    if not held:
        return f"reader of real hands, {name}: no held shape (no run where every joint stays steady)"
    lines = [f"reader of real hands, {name}: {len(held)} held shape(s); probability of the class read"]
    for h in held:
        r = h.reading
        seen = f" ({h.frames} frames' landmarks)" if h.frames and not h.image else ""
        where = f"  {h.image}:" if h.image else f"  {h.start_s:6.2f}-{h.end_s:6.2f} s"
        lines.append(f"{where}  {r.nearest:>2} p {r.probability:.2f}; "
                     f"runner-up {r.runner_up} {r.runner_up_probability:.2f}{seen}")
    return "\n".join(lines)


def human_readout_json(held: Sequence[HumanHeld], reader: LetterReader | None = None) -> str:
    reader = reader or default_reader()
    prov = reader.meta.get("provenance", {})
    return json.dumps({"reader": "sila_core/reader/reader.json", "model": reader.meta.get("model"),
                       "trained_at_commit": prov.get("commit"), "held_shapes": [h.as_dict() for h in held]},
                      separators=(",", ":"))
