"""Real hands for the reader: the shared data sets as MediaPipe landmarks, cached.

Three sources (see ../shared/data/README.md for their provenance and licences):

- `roboflow`: images/asl_letters_roboflow, photos of A-Z by many contributors. Its own split keeps
  each source photo in one folder: train/ holds 3 augmented copies of each of its sources, valid/
  and test/ one unaugmented copy of theirs. The source is the file name's prefix (A11_jpg... is A11).
- `digits`: images/asl_digits/Dataset, 20 photos per digit, split by their index in sorted file
  order (even / odd), as the template read-out's weights were calibrated on the even half.
- `signn`: landmarks/signn_letters, 2D MediaPipe landmarks (x, y, image-normalised) of 24 letters;
  no photos, no depth, no handedness.

MediaPipe runs only in `detect_folder` (through sila_core.extraction.mediapipe_hands); its results
are cached as NPZ under artifacts/reader/ so the training command and the tests reuse them.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sila_core.errors import ConfigError

NUM_LANDMARKS = 21
# The MediaPipe detector the cache was made with; a cache of another one is made again.
DETECTOR_NOTE = "mediapipe hands 0.10.14, static images, model_complexity 1, up to 2 hands, the larger hand"
CACHE_VERSION = 1


@dataclass(frozen=True)
class LandmarkSet:
    """One row per image (or SigNN sample).

    files: path relative to the data folder; labels: the letter or digit shown; groups: the
    source photo (copies of one photo share it); split: the data set's own split; detected: a
    hand was found; world (N, 21, 3) metres, MediaPipe's hand-centred frame (x right, y down,
    z away from the camera), NaN where none (and for SigNN); image (N, 21, 3) x, y normalised
    to the image and MediaPipe's relative depth (SigNN: no depth, NaN); right: the landmarks have
    a right hand's shape as seen in the image; aspect: the image's width / height.
    """

    name: str
    files: np.ndarray
    labels: np.ndarray
    groups: np.ndarray
    split: np.ndarray
    detected: np.ndarray
    world: np.ndarray
    image: np.ndarray
    right: np.ndarray
    aspect: np.ndarray

    def __len__(self) -> int:
        return int(self.labels.shape[0])

    def subset(self, mask: np.ndarray) -> LandmarkSet:
        fields = ("files", "labels", "groups", "split", "detected", "world", "image", "right", "aspect")
        return LandmarkSet(self.name, *(getattr(self, f)[mask] for f in fields))

    def save(self, path: Path, fingerprint: str) -> None:
        from sila_core.util.io import atomic_write

        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, lambda tmp: np.savez_compressed(
            tmp, version=np.array(CACHE_VERSION), fingerprint=np.array(fingerprint), name=np.array(self.name),
            files=self.files, labels=self.labels, groups=self.groups, split=self.split, detected=self.detected,
            world=self.world, image=self.image, right=self.right, aspect=self.aspect,
        ))

    @staticmethod
    def load(path: Path, fingerprint: str) -> LandmarkSet | None:
        """The cached set, or None where it is missing, unreadable or made from other inputs."""
        try:
            with np.load(path, allow_pickle=False) as z:
                if int(z["version"]) != CACHE_VERSION or str(z["fingerprint"]) != fingerprint:
                    return None
                return LandmarkSet(str(z["name"]), *(z[k] for k in (
                    "files", "labels", "groups", "split", "detected", "world", "image", "right", "aspect")))
        except (OSError, KeyError, ValueError):
            return None


def _fingerprint(root: Path, files: list[str]) -> str:
    """Names and sizes of the inputs and the detector: enough to tell a stale cache."""
    h = hashlib.sha256(DETECTOR_NOTE.encode())
    for f in files:
        h.update(f"{f}\t{(root / f).stat().st_size}\n".encode())
    return h.hexdigest()


def detect_files(root: Path, files: list[str], progress: bool = False) -> tuple[np.ndarray, ...]:
    """MediaPipe on each image: (detected, world, image, right, aspect), the larger hand of each."""
    import sys

    from sila_core.extraction.mediapipe_hands import DetectorConfig, HandDetector
    from sila_core.extraction.pipeline import read_image

    n = len(files)
    detected = np.zeros(n, dtype=bool)
    world = np.full((n, NUM_LANDMARKS, 3), np.nan)
    image = np.full((n, NUM_LANDMARKS, 3), np.nan)
    right = np.zeros(n, dtype=bool)
    aspect = np.ones(n)
    with HandDetector(static_image_mode=True, config=DetectorConfig()) as detector:
        for i, f in enumerate(files):
            rgb = read_image(root / f)
            aspect[i] = rgb.shape[1] / rgb.shape[0]
            dets = detector.detect(rgb)
            if dets:
                d = max(dets, key=lambda d: d.image_area)
                detected[i], world[i], image[i], right[i] = True, d.world_landmarks, d.image_landmarks, d.right_geometry
            if progress and (i + 1) % 200 == 0:
                print(f"  {root.name}: {i + 1}/{n} images, hand in {detected[: i + 1].mean():.0%}", file=sys.stderr)
    return detected, world, image, right, aspect


def _cached(name: str, root: Path, files: list[str], labels: list[str], groups: list[str], split: list[str],
            cache_dir: Path | None, progress: bool, detect: bool = True) -> LandmarkSet | None:
    fp = _fingerprint(root, files)
    path = cache_dir / f"{name}.npz" if cache_dir is not None else None
    if path is not None and (hit := LandmarkSet.load(path, fp)) is not None:
        return hit
    if not detect:
        return None
    detected, world, image, right, aspect = detect_files(root, files, progress)
    out = LandmarkSet(name, np.array(files), np.array(labels), np.array(groups), np.array(split),
                      detected, world, image, right, aspect)
    if path is not None:
        out.save(path, fp)
    return out


def _need(path: Path) -> Path:
    if not path.exists():
        raise ConfigError(f"{path}: not found, expected the shared data set (../shared/data/README.md)")
    return path


def roboflow_source(file_name: str) -> str:
    """The source photo of a Roboflow export's file: `A11_jpg.rf.<hash>.jpg` -> `A11`."""
    return file_name.split("_jpg")[0].split(".rf.")[0]


def roboflow_files(data: Path, folders: tuple[str, ...] = ("train", "valid", "test")) -> list[str]:
    root = _need(data / "images" / "asl_letters_roboflow")
    return [f"{d}/images/{p.name}" for d in folders for p in sorted((root / d / "images").glob("*.jpg"))]


def load_roboflow(data: Path, cache_dir: Path | None = None, folders: tuple[str, ...] = ("train", "valid", "test"),
                  progress: bool = False, detect: bool = True) -> LandmarkSet | None:
    """The photos of `folders` with their landmarks (None: not cached and `detect` is False)."""
    root = data / "images" / "asl_letters_roboflow"
    files = roboflow_files(data, folders)
    groups = [roboflow_source(Path(f).name) for f in files]
    # The letter is the source name's first character (A11 -> A); the YOLO label agrees (tests).
    labels = [g[0] for g in groups]
    split = [f.split("/")[0] for f in files]
    name = "roboflow" if folders == ("train", "valid", "test") else "roboflow-" + "-".join(folders)
    return _cached(name, root, files, labels, groups, split, cache_dir, progress, detect)


def held_out_roboflow(data: Path, cache_dir: Path | None) -> LandmarkSet:
    """The held-out photos (valid/, test/): from the whole set's cache where it is fresh, else
    MediaPipe on these 216 photos alone (cached apart)."""
    whole = load_roboflow(data, cache_dir, detect=False)
    if whole is not None:
        return whole.subset(whole.split != "train")
    out = load_roboflow(data, cache_dir, ("valid", "test"))
    assert out is not None
    return out


def load_digits(data: Path, cache_dir: Path | None = None, progress: bool = False) -> LandmarkSet:
    root = _need(data / "images" / "asl_digits" / "Dataset")
    files, labels, split = [], [], []
    for digit in range(10):
        paths = sorted(p for p in (root / str(digit)).iterdir() if p.suffix.lower() in (".jpg", ".jpeg", ".png"))
        for i, p in enumerate(paths):
            files.append(f"{digit}/{p.name}")
            labels.append(str(digit))
            split.append("even" if i % 2 == 0 else "odd")
    return _cached("digits", root, files, labels, list(files), split, cache_dir, progress)


def _signn_points(sample: list[float]) -> np.ndarray:
    """(21, 2) from SigNN's 42 numbers, interleaved (x0, y0, x1, y1, ...); `signn_order_check` tests it."""
    return np.asarray(sample, dtype=np.float64).reshape(NUM_LANDMARKS, 2)


def signn_order_check(samples: list[list[float]]) -> tuple[float, float]:
    """Mean length of the hand's bones (image units) read interleaved and read as two blocks:
    the right order gives the shorter, connected chains."""
    from sila_core.reader.features import BONES

    a = np.array(samples, dtype=np.float64)
    inter = a.reshape(-1, NUM_LANDMARKS, 2)
    blocks = np.stack([a[:, :NUM_LANDMARKS], a[:, NUM_LANDMARKS:]], axis=-1)
    def bone(p: np.ndarray) -> float:
        return float(np.mean([np.linalg.norm(p[:, j] - p[:, i], axis=-1).mean() for i, j in BONES]))
    return bone(inter), bone(blocks)


def load_signn(data: Path) -> LandmarkSet:
    path = _need(data / "landmarks" / "signn_letters" / "training_data.json")
    raw = json.loads(path.read_text())
    labels, image = [], []
    for letter in sorted(raw):
        for sample in raw[letter]:
            if len(sample) != 2 * NUM_LANDMARKS:
                raise ConfigError(f"{path}: a sample of {letter} has {len(sample)} numbers, expected 42")
            labels.append(letter)
            image.append(np.column_stack([_signn_points(sample), np.full(NUM_LANDMARKS, np.nan)]))
    n = len(labels)
    files = np.array([f"training_data.json#{lab}/{i}" for i, lab in enumerate(labels)])
    return LandmarkSet("signn", files, np.array(labels), files.copy(), np.full(n, "all"), np.ones(n, dtype=bool),
                       np.full((n, NUM_LANDMARKS, 3), np.nan), np.array(image), np.ones(n, dtype=bool), np.ones(n))
