"""The letter reader: a classifier of 21 hand landmarks trained on real signers' photos.

`default_reader()` loads the committed parameters (reader.json, made by
`python benchmarks/reader.py`); `viewer_landmarks(angles)` gives a model hand's landmarks as a
viewer sees them, so the same reader reads real footage and the simulated hand. Needs numpy
alone (no MediaPipe, no scikit-learn).
"""

from sila_core.reader.hand import viewer_landmarks
from sila_core.reader.model import (
    ASL_SAME_HANDSHAPE,
    HumanReading,
    LetterReader,
    ReaderError,
    default_reader,
    reader_class,
    reads_right,
)

__all__ = [
    "ASL_SAME_HANDSHAPE",
    "HumanReading",
    "LetterReader",
    "ReaderError",
    "default_reader",
    "reader_class",
    "reads_right",
    "viewer_landmarks",
]
