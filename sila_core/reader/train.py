"""Training the letter reader (scikit-learn, imported here only): features of real landmarks in,
a `LetterReader` with plain parameters out. `python benchmarks/reader.py` is the command."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sila_core.reader.data import LandmarkSet
from sila_core.reader.features import features
from sila_core.reader.model import Layer, LetterReader, reader_class

# The model kinds `fit` knows. Grouped 4-fold cross-validation on the Roboflow training photos
# (24 static letters, image x, y, z features) gave: logistic C=1 91.6%, C=0.3 91.4%, an RBF SVM
# (C=10) 92.8%, an MLP 64 (alpha 1e-2) 92.0%; world landmarks alone 91.0% (logistic), image and
# world landmarks side by side ("3d+world") 92.5%. The logistic regression is the reader: within
# about a point of the best, its parameters are a few hundred numbers per class (the SVM's are its
# support vectors, megabytes), and it trains in seconds.
CANDIDATES: dict[str, dict] = {
    "logistic": {"kind": "logistic", "C": 1.0},
    "mlp-64": {"kind": "mlp", "hidden": (64,), "alpha": 1e-2},
}
READER_MODEL = "logistic"
SEED = 0
# J and Z are movements: a photo of either is one moment of it (I or a pointing index, turned),
# not a handshape of its own, so the reader has no class for them.
MOVEMENT_LETTERS = ("J", "Z")


def landmark_points(ls: LandmarkSet, feature_set: str) -> np.ndarray:
    """(N, 21, d): MediaPipe's image landmarks, x times the aspect so that x and y share a unit;
    "3d" and "3d+world" with MediaPipe's depth (about x's scale), "2d" without."""
    p = ls.image.copy()
    p[..., 0] *= ls.aspect[:, None]
    return p[..., :2] if feature_set == "2d" else p


@dataclass(frozen=True)
class Samples:
    x: np.ndarray  # (N, F) features
    y: np.ndarray  # (N,) reader classes
    groups: np.ndarray  # (N,) source photo
    labels: np.ndarray  # (N,) the letter or digit shown


def samples(ls: LandmarkSet, feature_set: str, orientation: bool, mask: np.ndarray | None = None,
            classes: tuple[str, ...] | None = None) -> Samples:
    """The detected rows of `ls` (and `mask`), whose class is in `classes` (None: all)."""
    keep = ls.detected.copy() if mask is None else ls.detected & mask
    keep &= ~np.isin(ls.labels, MOVEMENT_LETTERS)
    y_all = np.array([reader_class(c) for c in ls.labels])
    if classes is not None:
        keep &= np.isin(y_all, classes)
    world = ls.world[keep] if feature_set == "3d+world" else None
    x = features(landmark_points(ls, feature_set)[keep], feature_set, orientation, world)
    return Samples(x, y_all[keep], ls.groups[keep], ls.labels[keep])


def concat(*parts: Samples) -> Samples:
    return Samples(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("x", "y", "groups", "labels")))


def fit(s: Samples, feature_set: str, orientation: bool, candidate: str = "mlp-64",
        meta: dict | None = None) -> LetterReader:
    from sklearn.linear_model import LogisticRegression
    from sklearn.neural_network import MLPClassifier

    spec = CANDIDATES[candidate]
    mean = s.x.mean(axis=0)
    scale = s.x.std(axis=0)
    scale = np.where(scale > 1e-9, scale, 1.0)  # a constant feature (none so far) must not divide by 0
    z = (s.x - mean) / scale
    if spec["kind"] == "logistic":
        clf = LogisticRegression(C=spec["C"], max_iter=5000).fit(z, s.y)
        layers = (Layer(clf.coef_.T.copy(), clf.intercept_.copy(), "identity"),)
    else:
        clf = MLPClassifier(hidden_layer_sizes=spec["hidden"], alpha=spec["alpha"], max_iter=2000,
                            random_state=SEED).fit(z, s.y)
        n = len(clf.coefs_)
        layers = tuple(Layer(w.copy(), b.copy(), "relu" if k < n - 1 else "identity")
                       for k, (w, b) in enumerate(zip(clf.coefs_, clf.intercepts_, strict=True)))
    return LetterReader(tuple(str(c) for c in clf.classes_), feature_set, orientation, mean, scale, layers,
                        dict(meta or {}, model=candidate))


def cross_validate(s: Samples, feature_set: str, orientation: bool, candidate: str, folds: int = 4) -> float:
    """Mean accuracy over grouped folds (no source photo on both sides)."""
    from sklearn.model_selection import GroupKFold

    right = 0
    for train, test in GroupKFold(n_splits=folds).split(s.x, s.y, s.groups):
        part = Samples(s.x[train], s.y[train], s.groups[train], s.labels[train])
        reader = fit(part, feature_set, orientation, candidate)
        right += int((predict_features(reader, s.x[test]) == s.y[test]).sum())
    return right / len(s.y)


def predict_features(reader: LetterReader, x: np.ndarray) -> np.ndarray:
    """The reader's classes for features already computed (N, F)."""
    return np.array(reader.classes)[np.argmax(reader.logits(x), axis=1)]
