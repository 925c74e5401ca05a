"""The letter reader: a small classifier of hand landmarks trained on real signers.

Its fitted parameters are a plain, versioned JSON file (`PARAMS_PATH`, written by
`python benchmarks/reader.py`): the class names, the feature set, the standardisation and the
layers of a multilayer perceptron (a logistic regression is one with no hidden layer), with the
data's provenance and the accuracy measured when it was trained. It is validated at load; a bad
file gives a one-line `ReaderError`. Reading needs numpy alone: no scikit-learn, no MediaPipe.

ASL writes some digits with a letter's handshape (0 and O, 2 and V, 6 and W, 9 and F): one shape in
the language itself, told apart by context. The reader has one class for each such pair, named
after the letter; `reads_right` counts a digit read as its letter as right. These are not the
model hand's twins (shapes it cannot tell apart): those count as wrong.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from sila_core.errors import SiLaError
from sila_core.reader.features import FEATURE_SETS, feature_names, features

FORMAT = "sila-letter-reader"
VERSION = 1
PARAMS_PATH = Path(__file__).with_name("reader.json")
ACTIVATIONS = ("relu", "identity")
ASL_SAME_HANDSHAPE: dict[str, str] = {"0": "O", "2": "V", "6": "W", "9": "F"}


class ReaderError(SiLaError, ValueError):
    """A reader parameter file is missing or malformed."""


def reads_right(char: str, read: str) -> bool:
    """Whether a reader's class `read` is the character `char` (a digit's ASL letter counts)."""
    c = char.upper()
    return read == c or ASL_SAME_HANDSHAPE.get(c) == read


def reader_class(char: str) -> str:
    """The reader's class for a character: itself, or its ASL letter for 0, 2, 6, 9."""
    c = char.upper()
    return ASL_SAME_HANDSHAPE.get(c, c)


@dataclass(frozen=True)
class Layer:
    weights: np.ndarray  # (inputs, outputs)
    bias: np.ndarray  # (outputs,)
    activation: str  # applied after this layer; the last layer's output goes to a softmax


@dataclass(frozen=True)
class HumanReading:
    """The class read, its probability, and the runner-up."""

    nearest: str
    probability: float
    runner_up: str
    runner_up_probability: float


@dataclass(frozen=True)
class LetterReader:
    classes: tuple[str, ...]
    feature_set: str
    orientation: bool
    mean: np.ndarray
    scale: np.ndarray
    layers: tuple[Layer, ...]
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def num_features(self) -> int:
        return int(self.mean.shape[0])

    def features(self, landmarks: np.ndarray, world: np.ndarray | None = None) -> np.ndarray:
        return features(landmarks, self.feature_set, self.orientation, world)

    def logits(self, x: np.ndarray) -> np.ndarray:
        """(N, K) the last layer's outputs for (N, F) features."""
        z = (np.atleast_2d(x) - self.mean) / self.scale
        for layer in self.layers:
            z = z @ layer.weights + layer.bias
            if layer.activation == "relu":
                z = np.maximum(z, 0.0)
        return z

    def probabilities(self, landmarks: np.ndarray, world: np.ndarray | None = None) -> np.ndarray:
        """(N, K) class probabilities for (N, 21, d) or (21, d) landmarks: MediaPipe's image
        landmarks (x times width / height, y, z) and, where there are, its world landmarks; a
        model hand's 3D points alone (in the viewer's frame, any unit)."""
        p = np.asarray(landmarks, dtype=np.float64)
        w = None if world is None else np.asarray(world, dtype=np.float64).reshape(-1, *p.shape[-2:])
        z = self.logits(self.features(p.reshape(-1, *p.shape[-2:]), w))
        e = np.exp(z - z.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def predict(self, landmarks: np.ndarray, world: np.ndarray | None = None) -> np.ndarray:
        return np.array(self.classes)[np.argmax(self.probabilities(landmarks, world), axis=1)]

    def read(self, landmarks: np.ndarray, world: np.ndarray | None = None) -> list[HumanReading]:
        out = []
        for row in self.probabilities(landmarks, world):
            first, second = np.argsort(-row, kind="stable")[:2]
            out.append(HumanReading(self.classes[first], float(row[first]), self.classes[second], float(row[second])))
        return out

    # ---- the parameter file ----
    def as_json(self) -> dict[str, Any]:
        def r(a: np.ndarray) -> list:
            return np.vectorize(lambda v: float(f"{v:.6g}"), otypes=[float])(a).tolist()

        return {
            "format": FORMAT,
            "version": VERSION,
            "classes": list(self.classes),
            "features": {"set": self.feature_set, "orientation": self.orientation, "count": self.num_features},
            "standardize": {"mean": r(self.mean), "scale": r(self.scale)},
            "layers": [{"weights": r(x.weights), "bias": r(x.bias), "activation": x.activation} for x in self.layers],
            **self.meta,
        }

    def save(self, path: Path) -> Path:
        from sila_core.util.io import write_text

        return write_text(path, json.dumps(self.as_json(), separators=(",", ":")) + "\n")

    @classmethod
    def from_json(cls, data: Any, where: str = "reader") -> LetterReader:
        def bad(what: str) -> ReaderError:
            return ReaderError(f"{where}: {what}")

        if not isinstance(data, dict):
            raise bad(f"expected a JSON object ({FORMAT})")
        if data.get("format") != FORMAT or data.get("version") != VERSION:
            raise bad(f"format {data.get('format')!r} version {data.get('version')!r}, expected {FORMAT!r} version {VERSION}")
        classes = data.get("classes")
        if (not isinstance(classes, list) or len(classes) < 2 or len(set(classes)) != len(classes)
                or not all(isinstance(c, str) and c for c in classes)):
            raise bad("classes: expected a list of at least two distinct names")
        feats = data.get("features")
        if not isinstance(feats, dict) or feats.get("set") not in FEATURE_SETS or not isinstance(feats.get("orientation"), bool):
            raise bad(f"features: expected {{set: {' or '.join(FEATURE_SETS)}, orientation: true or false, count}}")
        n = len(feature_names(feats["set"], feats["orientation"]))
        if feats.get("count") != n:
            raise bad(f"features.count = {feats.get('count')!r}, expected {n} for that feature set")

        def array(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
            try:
                a = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise bad(f"{name}: expected numbers of shape {shape}") from None
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise bad(f"{name}: expected finite numbers of shape {shape}, got shape {a.shape}")
            return a

        std = data.get("standardize")
        if not isinstance(std, dict):
            raise bad("standardize: expected {mean, scale}")
        mean = array(std.get("mean"), (n,), "standardize.mean")
        scale = array(std.get("scale"), (n,), "standardize.scale")
        if np.any(scale <= 0):
            raise bad("standardize.scale: expected positive numbers")
        raw_layers = data.get("layers")
        if not isinstance(raw_layers, list) or not raw_layers:
            raise bad("layers: expected a non-empty list")
        layers, width = [], n
        for k, lay in enumerate(raw_layers):
            if not isinstance(lay, dict) or lay.get("activation") not in ACTIVATIONS:
                raise bad(f"layers[{k}]: expected {{weights, bias, activation: {' or '.join(ACTIVATIONS)}}}")
            out = len(lay["bias"]) if isinstance(lay.get("bias"), list) else -1
            w = array(lay.get("weights"), (width, out), f"layers[{k}].weights")
            b = array(lay.get("bias"), (out,), f"layers[{k}].bias")
            layers.append(Layer(w, b, lay["activation"]))
            width = out
        if width != len(classes):
            raise bad(f"the last layer has {width} outputs, expected one per class ({len(classes)})")
        meta = {k: v for k, v in data.items() if k not in ("format", "version", "classes", "features", "standardize", "layers")}
        return cls(tuple(classes), feats["set"], feats["orientation"], mean, scale, tuple(layers), meta)

    @classmethod
    def load(cls, path: Path | str = PARAMS_PATH) -> LetterReader:
        path = Path(path)
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ReaderError(f"{path}: cannot read the reader's parameters ({type(exc).__name__})") from None
        try:
            data = json.loads(text, parse_constant=lambda c: math.nan)
        except json.JSONDecodeError as exc:
            raise ReaderError(f"{path}: not JSON ({exc.msg} at line {exc.lineno}), expected {FORMAT} parameters") from None
        return cls.from_json(data, str(path))


@cache
def default_reader() -> LetterReader:
    """The committed reader (sila_core/reader/reader.json)."""
    return LetterReader.load(PARAMS_PATH)
