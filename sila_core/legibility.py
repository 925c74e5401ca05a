"""Legibility of a fingerspelled word: what a reader sees the hand form at each letter's hold.

`spell_score(controller, motion)` runs the word's whole duration with the evaluation protocol,
scores it per 2000 steps (the mean reward per step x 2000, so words of any length compare with
the letters' scores), and reads the simulated hand's shape at the end of each letter's hold by
two readers:

- the templates (`sila_core.motion.readout`): the nearest of SiLa's own alphabet shapes. Against
  twin classes (`letters_correct`, `character_error_rate`) a letter the hand cannot show (V, held
  as U) counts as right; against the text (`template_right_text`, `template_cer_text`) it does not;
- the letter reader trained on real signers (`sila_core.reader`): the hand's 21 landmarks by
  forward kinematics, as a viewer sees them, classified (`human_right_text`, `human_cer_text`),
  against the text. A digit that ASL writes with a letter's handshape (0 O, 2 V, 6 W, 9 F) is
  right when read as that letter, for both readers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sila_core.env import Controller, EnvConfig
from sila_core.errors import ConfigError
from sila_core.evaluation import EvaluationResult, evaluate
from sila_core.motion import ReferenceMotion
from sila_core.motion.alphabet import alphabet
from sila_core.motion.readout import Reading, ReadoutConfig, classify, reads_as
from sila_core.motion.words import LetterHold, letter_holds
from sila_core.reader import HumanReading, LetterReader, default_reader, reader_class
from sila_core.reader.hand import hand_viewer_landmarks

# The pose read for a hold is the mean over its last quarter: the hand has settled by then
# if it ever will, and a reader sees the shape it arrives at.
READ_WINDOW = 0.25
# The simulated hand is read by its fingertips (mm), not by the angle weights calibrated on
# photos: those trust the thumb least, and letters that differ by the thumb alone (G and L, A and
# S) are then only 0.03-0.04 rad apart, where every class is 20 mm apart by fingertips. On the
# spelling benchmark both read every letter; the fingertips keep the wider margin to the runner-up.
SPELLING_READOUT = ReadoutConfig(distance="fingertips")


@dataclass(frozen=True)
class LetterReading:
    hold: LetterHold
    expected: str  # the class the letter is read as (twins share one)
    reading: Reading
    hand_model: str = "paper15"
    human: HumanReading | None = None  # the letter reader's, where it read the hold

    @property
    def read(self) -> str:
        """The class read, named as `expected` names it."""
        return reads_as(self.reading.nearest, self.hand_model)

    @property
    def correct(self) -> bool:
        return self.read == self.expected

    @property
    def text_class(self) -> str:
        """The character as a reader of real hands names it (0, 2, 6, 9 as their ASL letters)."""
        return reader_class(self.hold.char)

    @property
    def template_right_text(self) -> bool:
        return self.reading.nearest == self.text_class

    @property
    def human_read(self) -> str:
        return self.human.nearest if self.human is not None else "?"

    @property
    def human_right_text(self) -> bool:
        return self.human_read == self.text_class


@dataclass(frozen=True)
class SpellingResult:
    evaluation: EvaluationResult
    score_per_2000: float
    letters: list[LetterReading]

    @property
    def letters_correct(self) -> int:
        return sum(r.correct for r in self.letters)

    @property
    def read_text(self) -> str:
        return "".join(r.read for r in self.letters)

    @property
    def expected_text(self) -> str:
        return "".join(r.expected for r in self.letters)

    @property
    def character_error_rate(self) -> float:
        return edit_distance(self.read_text, self.expected_text) / max(1, len(self.expected_text))

    @property
    def text_classes(self) -> str:
        return "".join(r.text_class for r in self.letters)

    @property
    def template_read_text(self) -> str:
        return "".join(r.reading.nearest for r in self.letters)

    @property
    def template_right_text(self) -> int:
        return sum(r.template_right_text for r in self.letters)

    @property
    def template_cer_text(self) -> float:
        return edit_distance(self.template_read_text, self.text_classes) / max(1, len(self.letters))

    @property
    def human_read_text(self) -> str:
        return "".join(r.human_read for r in self.letters)

    @property
    def human_right_text(self) -> int:
        return sum(r.human_right_text for r in self.letters)

    @property
    def human_cer_text(self) -> float:
        return edit_distance(self.human_read_text, self.text_classes) / max(1, len(self.letters))


def edit_distance(a: str, b: str) -> int:
    """Levenshtein distance (insertions, deletions, substitutions)."""
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


def word_steps(motion: ReferenceMotion, env_config: EnvConfig | None = None) -> int:
    dt = (env_config or EnvConfig()).sim.control_dt
    return max(1, int(np.floor(motion.duration / dt + 1e-9)))


Landmarks = Callable[[np.ndarray], np.ndarray]


def read_holds(angles: np.ndarray, times: np.ndarray, holds: list[LetterHold],
               config: ReadoutConfig = SPELLING_READOUT, reader: LetterReader | None = None,
               landmarks: Landmarks | None = None) -> list[LetterReading]:
    """Read `angles` (T, J) at times `times` (T,) over the last part of each hold, by the
    templates and by `reader` (None: the committed one) on `landmarks(poses)`, the hand's 21
    landmarks in the viewer's frame (None: `config.hand_model`'s forward kinematics)."""
    poses = []
    for hold in holds:
        start = hold.end - READ_WINDOW * (hold.end - hold.start)
        mask = (times >= start) & (times <= hold.end)
        if not mask.any():
            mask = np.abs(times - hold.end) == np.abs(times - hold.end).min()
        poses.append(angles[mask].mean(axis=0))
    if not poses:
        return []
    readings = classify(np.array(poses), config)
    if landmarks is None:
        landmarks = lambda a: hand_viewer_landmarks(a, config.hand_model)  # noqa: E731
    human = (reader or default_reader()).read(landmarks(np.array(poses)))
    table = alphabet(config.hand_model)
    return [LetterReading(h, table[h.char].reads_as, r, config.hand_model, m)
            for h, r, m in zip(holds, readings, human, strict=True)]


def spell_score(controller: Controller, motion: ReferenceMotion, env_config: EnvConfig | None = None,
                config: ReadoutConfig = SPELLING_READOUT) -> SpellingResult:
    holds = letter_holds(motion)
    if not holds:
        raise ConfigError(f"{motion.name}: no letter holds in its metadata, expected a motion composed from text")
    steps = word_steps(motion, env_config or getattr(controller, "env_config", None))
    result = evaluate(controller, motion, steps, env_config)
    readings = read_holds(result.trace.sim_angles, result.trace.time, holds, config)
    return SpellingResult(result, result.total / result.steps * 2000.0, readings)
