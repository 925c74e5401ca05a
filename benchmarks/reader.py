"""Train the letter reader on real signers' landmarks and measure it on hands it never saw.

    python benchmarks/reader.py                      # cache landmarks, train, write the reader and the tables
    python benchmarks/reader.py --out docs/results   # also the committed per-letter table

Data (../shared/data, or SILA_SHARED_DATA; see sila_core/reader/data.py): the Roboflow letter photos
(split by source photo: train/ for training, valid/ and test/ held out), the ASL digit photos (even
half for training, odd half held out), and SigNN's 2D landmarks (for the cross-source figure).
MediaPipe runs once per photo; its landmarks are cached in artifacts/reader/ (made again when
missing or stale).

1. The reader: 3D handshape and orientation features of MediaPipe's world landmarks; the model is
   chosen among `sila_core.reader.train.CANDIDATES` by grouped 4-fold cross-validation on the
   training part alone, fitted on it, and written to sila_core/reader/reader.json with its
   provenance and its held-out accuracy.
2. Held out: per letter and per digit, beside the template read-out (the SiLa hand fitted to the
   same landmarks, library all, read against the letter shown and with twins counted right).
3. Cross-source, on the features both sources have (image x, y: no depth): trained on Roboflow,
   tested on SigNN, and the reverse, over the 24 static letters both hold.
4. SiLa's alphabets, on each hand model (paper15, human23): each handshape through the hand's
   forward kinematics, seen by the viewer (sila_core.reader.hand), read by the reader; and the
   alphabet and the digits held in the simulation (retargeting, 1.5 letters/s), read by both readers
   against the text.

Writes OUT/reader.csv (every figure, one row per table and class), OUT/reader_alphabet.csv and
OUT/reader_held.csv.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from sila_core.reader import data as rdata  # noqa: E402
from sila_core.reader import train as rtrain  # noqa: E402
from sila_core.reader.model import PARAMS_PATH, LetterReader, reads_right  # noqa: E402

STATIC_LETTERS = tuple(c for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ" if c not in "JZ")
DIGITS = tuple("0123456789")


def per_class(labels: np.ndarray, read: np.ndarray, table: str, order: tuple[str, ...]) -> list[dict]:
    rows = []
    for c in order:
        sel = labels == c
        if sel.any():
            right = int(sum(reads_right(c, r) for r in read[sel]))
            rows.append({"table": table, "class": c, "samples": int(sel.sum()), "right": right,
                         "accuracy": right / int(sel.sum())})
    return rows


def total(rows: list[dict], classes: tuple[str, ...]) -> tuple[int, int]:
    sel = [r for r in rows if r["class"] in classes]
    return sum(r["right"] for r in sel), sum(r["samples"] for r in sel)


def pct(right: int, n: int) -> str:
    return f"{right}/{n} = {100 * right / max(n, 1):.1f}%"


def template_reads(ls: rdata.LandmarkSet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each detected row: the fitted SiLa hand's angles, its template class (library all) and
    the class of its twin group."""
    from sila_core.extraction.fit import FitConfig, fit_series
    from sila_core.motion.readout import ReadoutConfig, classify, reads_as

    rows = np.flatnonzero(ls.detected)
    angles = np.empty((len(rows), 15))
    for k, i in enumerate(rows):
        xy = ls.image[i, None, :, :2] * np.array([ls.aspect[i], 1.0])
        angles[k] = fit_series(ls.world[i, None], xy, bool(ls.right[i]), FitConfig(), sequential=False)[0]
    read = np.array([r.nearest for r in classify(angles, ReadoutConfig())])
    return angles, read, np.array([reads_as(r) for r in read])


def twin_right(labels: np.ndarray, groups_read: np.ndarray) -> np.ndarray:
    from sila_core.motion.readout import reads_as

    return np.array([reads_as(c) == g for c, g in zip(labels, groups_read, strict=True)])


def held_in_simulation(text: str, hand: str, rate: float = 1.5) -> dict:
    """`text` composed on `hand`, signed by retargeting, each hold read by both readers."""
    from sila_core.env import EnvConfig
    from sila_core.evaluation import evaluate_retargeting
    from sila_core.legibility import read_holds, word_steps
    from sila_core.motion.readout import ReadoutConfig
    from sila_core.motion.words import SpellingConfig, compose, letter_holds
    from sila_core.sim import SimConfig

    motion = compose(text, SpellingConfig(rate=rate), hand=hand)
    config = EnvConfig(sim=SimConfig(hand_model=hand))
    result = evaluate_retargeting(motion, word_steps(motion, config), config)
    read = read_holds(result.trace.sim_angles, result.trace.time, letter_holds(motion),
                      ReadoutConfig(distance="fingertips", hand_model=hand))
    return {"text": text, "letters": len(read), "templates": "".join(r.reading.nearest for r in read),
            "templates_right": sum(r.template_right_text for r in read),
            "human": "".join(r.human_read for r in read), "human_right": sum(r.human_right_text for r in read)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_data = Path(os.environ.get("SILA_SHARED_DATA", REPO.parent / "shared" / "data"))
    ap.add_argument("--data", type=Path, default=default_data)
    ap.add_argument("--cache", type=Path, default=REPO / "artifacts" / "reader")
    ap.add_argument("--params", type=Path, default=PARAMS_PATH, help="where to write the reader")
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "reader")
    args = ap.parse_args()
    started = time.monotonic()
    rob = rdata.load_roboflow(args.data, args.cache, progress=True)
    dig = rdata.load_digits(args.data, args.cache, progress=True)
    sig = rdata.load_signn(args.data)
    # No source photo on both sides of the split (the data set's own split promises it; check).
    assert not set(rob.groups[rob.split == "train"]) & set(rob.groups[rob.split != "train"])
    train_mask, test_mask = rob.split == "train", rob.split != "train"
    for name, ls in (("roboflow", rob), ("digits", dig)):
        print(f"{name}: {len(ls)} images, hand detected in {ls.detected.sum()} ({ls.detected.mean():.1%})")

    # ---- 1. the reader --------------------------------------------------------------------------
    fs, orient = "3d+world", True
    train = rtrain.concat(rtrain.samples(rob, fs, orient, train_mask), rtrain.samples(dig, fs, orient, dig.split == "even"))
    best = rtrain.READER_MODEL
    cv = {best: rtrain.cross_validate(train, fs, orient, best)}
    print(f"grouped 4-fold cross-validation on the training part ({best}): {100 * cv[best]:.1f}%")
    test_rob = rtrain.samples(rob, fs, orient, test_mask)
    test_dig = rtrain.samples(dig, fs, orient, dig.split == "odd")
    commit = os.popen(f"git -C {REPO} rev-parse --short HEAD").read().strip()
    meta = {
        "provenance": {
            "trained_by": "python benchmarks/reader.py",
            "commit": commit,
            "landmarks": rdata.DETECTOR_NOTE + "; image landmarks x (times width / height), y, z, and world landmarks",
            "data": {
                "roboflow": "images/asl_letters_roboflow (David Lee, American Sign Language Letters v1, public domain; "
                            "repository Beastojenisto/AmericanSignLanguageDetectorYOLOv8 @ 0199412f): train/ photos",
                "digits": "images/asl_digits (ardamavi/Sign-Language-Digits-Dataset @ 4b09433e, Apache-2.0): "
                          "the even half of each digit's photos in sorted file order",
            },
            "training_samples": int(len(train.y)),
            "cross_validation": {c: round(v, 4) for c, v in cv.items()},
        },
    }
    reader = rtrain.fit(train, fs, orient, best, meta)
    rob_read = rtrain.predict_features(reader, test_rob.x)
    dig_read = rtrain.predict_features(reader, test_dig.x)
    rows = per_class(test_rob.labels, rob_read, "reader, held-out photos", STATIC_LETTERS)
    rows += per_class(test_dig.labels, dig_read, "reader, held-out photos", DIGITS)
    static_right, static_n = total(rows, STATIC_LETTERS)
    digit_right, digit_n = total(rows, DIGITS)
    reader = LetterReader(reader.classes, fs, orient, reader.mean, reader.scale, reader.layers, {
        **reader.meta,
        "held_out": {
            "roboflow_static_letters": {"split": "valid/ and test/ (one unaugmented copy of each source photo)",
                                        "right": static_right, "samples": static_n},
            "digits": {"split": "the odd half", "right": digit_right, "samples": digit_n},
        },
    })
    reader.save(args.params)
    print(f"wrote {args.params} ({best}, {len(reader.classes)} classes, {reader.num_features} features, "
          f"{args.params.stat().st_size // 1024} KiB)")
    print(f"held out: static letters {pct(static_right, static_n)}, digits {pct(digit_right, digit_n)}")

    # Ablation: without the orientation features.
    plain = rtrain.fit(rtrain.concat(rtrain.samples(rob, fs, False, train_mask),
                                     rtrain.samples(dig, fs, False, dig.split == "even")), fs, False, best)
    plain_read = rtrain.predict_features(plain, rtrain.samples(rob, fs, False, test_mask).x)
    rows += per_class(test_rob.labels, plain_read, "reader without orientation, held-out photos",
                      STATIC_LETTERS)

    # ---- 2. templates on the same held-out landmarks -------------------------------------------
    held = rob.subset(test_mask & ~np.isin(rob.labels, rtrain.MOVEMENT_LETTERS))
    angles, tread, tgroup = template_reads(held)
    labels = held.labels[held.detected]
    rows += per_class(labels, tread, "templates, held-out photos", STATIC_LETTERS)
    ok_twin = twin_right(labels, tgroup)
    rows += per_class(labels, np.where(ok_twin, labels, "?"), "templates (twins right), held-out photos",
                      STATIC_LETTERS)
    dheld = dig.subset(dig.split == "odd")
    dangles, dtread, dtgroup = template_reads(dheld)
    dlabels = dheld.labels[dheld.detected]
    rows += per_class(dlabels, dtread, "templates, held-out photos", DIGITS)
    rows += per_class(dlabels, np.where(twin_right(dlabels, dtgroup), dlabels, "?"),
                      "templates (twins right), held-out photos", DIGITS)
    # What `read` does with an extracted motion: the reader on the fitted SiLa hand.
    from sila_core.reader.hand import viewer_landmarks

    fk_read = reader.predict(viewer_landmarks(angles))
    rows += per_class(labels, fk_read, "reader on the fitted SiLa hand, held-out photos",
                      STATIC_LETTERS)
    rows += per_class(dlabels, reader.predict(viewer_landmarks(dangles)),
                      "reader on the fitted SiLa hand, held-out photos", DIGITS)

    # ---- 3. cross-source, 2D ------------------------------------------------------------------
    f2 = "2d"
    cls = STATIC_LETTERS
    rob2_train = rtrain.samples(rob, f2, True, train_mask, cls)
    rob2_test = rtrain.samples(rob, f2, True, test_mask, cls)
    rob2_all = rtrain.samples(rob, f2, True, None, cls)
    sig2 = rtrain.samples(sig, f2, True, None, cls)
    within = rtrain.fit(rob2_train, f2, True, best)
    rows += per_class(rob2_test.labels, rtrain.predict_features(within, rob2_test.x),
                      "2d: Roboflow train -> Roboflow held-out", cls)
    r2s = rtrain.fit(rob2_all, f2, True, best)
    rows += per_class(sig2.labels, rtrain.predict_features(r2s, sig2.x), "2d: Roboflow -> SigNN", cls)
    s2r = rtrain.fit(sig2, f2, True, best)
    rows += per_class(rob2_test.labels, rtrain.predict_features(s2r, rob2_test.x), "2d: SigNN -> Roboflow held-out", cls)
    sig_cv = rtrain.cross_validate(sig2, f2, True, best, folds=5)
    print(f"SigNN within itself (5 folds by sample: the people are not labelled): {100 * sig_cv:.1f}%")

    # ---- 4. SiLa's alphabets: each shape by forward kinematics, and every letter held in simulation
    from sila_core.model.hands import HAND_MODELS
    from sila_core.motion.alphabet import alphabet
    from sila_core.reader.hand import hand_viewer_landmarks

    alpha, held_rows = [], []
    for hand in HAND_MODELS:
        table = alphabet(hand)
        names = list(table)
        readings = reader.read(hand_viewer_landmarks(np.array([table[n].angles for n in names]), hand))
        alpha += [{"hand": hand, "shape": n, "twin_of": getattr(table[n], "twin_of", None) or "", "read": r.nearest,
                   "probability": round(r.probability, 3), "runner_up": r.runner_up,
                   "runner_up_probability": round(r.runner_up_probability, 3), "right": reads_right(n, r.nearest)}
                  for n, r in zip(names, readings, strict=True)]
        for text in ("ABCDEFGHIJKLMNOPQRSTUVWXYZ", "0123456789"):
            held_rows.append({"hand": hand, **held_in_simulation(text, hand)})

    # ---- report -----------------------------------------------------------------------------------
    import csv

    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "reader.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, ["table", "class", "samples", "right", "accuracy"])
        w.writeheader()
        w.writerows({**r, "accuracy": round(r["accuracy"], 4)} for r in rows)
    for name, table_rows in (("reader_alphabet.csv", alpha), ("reader_held.csv", held_rows)):
        with (args.out / name).open("w", newline="") as fh:
            w = csv.DictWriter(fh, list(table_rows[0]))
            w.writeheader()
            w.writerows(table_rows)
    tables = list(dict.fromkeys(r["table"] for r in rows))
    print("\n| table | static letters | digits |\n|---|---|---|")
    for t in tables:
        sel = [r for r in rows if r["table"] == t]
        cells = []
        for group in (STATIC_LETTERS, DIGITS):
            r_, n_ = total(sel, group)
            cells.append(pct(r_, n_) if n_ else "")
        print(f"| {t} | " + " | ".join(cells) + " |")
    print("\nper class (right / samples):\n| class | " + " | ".join(tables) + " |\n|---|" + "---|" * len(tables))
    for c in STATIC_LETTERS + DIGITS:
        cells = []
        for t in tables:
            hit = [r for r in rows if r["table"] == t and r["class"] == c]
            cells.append(f"{hit[0]['right']}/{hit[0]['samples']}" if hit else "")
        print(f"| {c} | " + " | ".join(cells) + " |")
    for hand in dict.fromkeys(a["hand"] for a in alpha):
        sel = [a for a in alpha if a["hand"] == hand]
        print(f"\nSiLa's alphabet on {hand} read by the reader: {sum(a['right'] for a in sel)}/{len(sel)} as meant")
        print("| shape | read | p | runner-up |\n|---|---|---|---|")
        for a in sel:
            print(f"| {a['shape']}{' (= ' + a['twin_of'] + ')' if a['twin_of'] else ''} | {a['read']}"
                  f"{'' if a['right'] else ' ✗'} | {a['probability']:.2f} | {a['runner_up']} {a['runner_up_probability']:.2f} |")
    print("\nheld in the simulation (retargeting, 1.5 letters/s), against the text:\n"
          "| hand | text | templates read | right | reader read | right |\n|---|---|---|---|---|---|")
    for h in held_rows:
        print(f"| {h['hand']} | {h['text']} | {h['templates']} | {h['templates_right']}/{h['letters']} | "
              f"{h['human']} | {h['human_right']}/{h['letters']} |")
    confusions = Counter((lab, r) for lab, r in zip(test_rob.labels, rob_read, strict=True) if not reads_right(lab, r))
    print("\nreader's most frequent confusions on held-out letters: "
          + ", ".join(f"{a}->{b} {k}" for (a, b), k in confusions.most_common(10)))
    print(f"\nwrote {args.out}/reader.csv, reader_alphabet.csv, reader_held.csv ({time.monotonic() - started:.0f} s)")


if __name__ == "__main__":
    main()
