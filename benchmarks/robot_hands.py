"""Which letters each hand model can sign: the ASL alphabet on paper15, human23 and the robot hands.

    python benchmarks/robot_hands.py                       # all four hands, 36 letters and digits
    python benchmarks/robot_hands.py --hands shadow leap   # some hands
    python benchmarks/robot_hands.py --out DIR             # default artifacts/benchmarks/robot_hands/
    python benchmarks/robot_hands.py --words 0             # the letters only, no spelled words

For every hand model and every letter and digit of its alphabet (`sila_core.motion.alphabet`; the
robots' are human23's retargeted, `sila_core.motion.alphabet_robots`), against human23's shape of
the letter (`alphabet_robots.measure`):

- the retargeting error: fingertip RMS (mm) in the palm frame, from the wrist landmark, the hand
  scaled to human23's size (the fingers the hand has);
- the contacts kept: the letter's contact pairs whose surfaces are within 0.5 mm on the hand;
- the deepest self-contact of the shape (the contact model) and held for 1 s in the simulation
  (`HandSim`, self-collision on, PD toward the shape; J and Z, where the hand moves them (human23,
  shadow), at their path's end, where they are read; their handshape measured at the start);
- the letter read, on the held pose, by the template read-out (`sila_core.motion.readout`, the
  hand's own alphabet, by fingertips) and by the reader of real hands (`sila_core.reader`);
- legible: the shape's verdict (`alphabet_robots.verdict`: human23's handshape nearest, contacts
  made, the orientation, a finger the hand lacks, a movement it does not make) and both readers
  right (a twin read as its class by the templates, a digit as its ASL letter by the reader).

And for every hand, spelled words at 4 letters/s (`WORD_RATE`): "VOX QUIZ JUMPY" and the first
`--words` held-out words (`sila_core.motion.wordlist.HELD_OUT`), composed with planned moves on the
hand's alphabet and tracked by the feedback zero point, self-collision on: the score per 2000 steps,
the deepest self-contact, and the letters read right against the text by the template read-out
and by the reader of real hands.

Writes OUT/robot_hands.parquet (one row per hand and letter), OUT/robot_hands_words.parquet (one
row per hand and word) and OUT/robot_hands.png (letters x hands: legible, shape right but misread,
shape not legible). Deterministic: a rerun gives the same table.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

REPO = Path(__file__).resolve().parents[1]
HANDS = ("paper15", "human23", "shadow", "leap")
HOLD_STEPS = 240  # 1 s at 240 Hz
WORD_RATE = 4.0  # letters/s
PHRASE = "VOX QUIZ JUMPY"


def held(sim, angles: np.ndarray, steps: int = HOLD_STEPS) -> tuple[np.ndarray, float]:  # noqa: ANN001
    """The pose after `steps` PD steps toward `angles` from it, and the deepest penetration (m) on the way."""
    sim.reset(angles)
    deepest = sim.penetration()
    for _ in range(steps):
        sim.step(angles)
        deepest = max(deepest, sim.penetration())
    return sim.joint_state()[0], deepest


def hand_rows(hand: str) -> list[dict]:
    from sila_core.motion import alphabet_human23 as h23
    from sila_core.motion import alphabet_robots as ar
    from sila_core.motion.alphabet import alphabet
    from sila_core.motion.readout import ReadoutConfig, classify
    from sila_core.reader import default_reader, reads_right
    from sila_core.reader.hand import hand_viewer_landmarks
    from sila_core.sim import HandSim, SimConfig
    from sila_core.sim.contact import ContactModel

    table = alphabet(hand)
    config = ReadoutConfig(distance="fingertips", hand_model=hand)
    reader = default_reader()
    rows = []
    with ContactModel(hand) as model, HandSim(SimConfig(self_collision=True, hand_model=hand)) as sim:
        for letter in h23.ALPHABET:
            shape = table[letter]
            angles = np.asarray(shape.angles, dtype=np.float64)
            m = ar.measure(hand, letter, angles, model)
            if hand in ar.ROBOTS:
                reasons = list(shape.not_legible)
            else:
                reasons = ar.verdict(hand, letter, angles, m, moves=hand == ar.SOURCE)
            if getattr(shape, "movement", None) is not None:  # J and Z: held where their path ends
                angles = shape.movement.key_poses(angles)[-1]
            q, deepest_held = held(sim, angles)
            template = classify(q[None], config)[0]
            human = reader.read(hand_viewer_landmarks(q, hand))[0]
            template_right = table[template.nearest].reads_as == shape.reads_as
            reader_right = reads_right(letter, human.nearest)
            gaps = m["contact_gaps_mm"]
            rows.append({
                "hand": hand, "letter": letter, "class": shape.reads_as,
                "tip_rms_mm": m["tip_rms_mm"],
                "nearest_human23_handshape": m["nearest_handshape"],
                "contacts_required": len(gaps),
                "contacts_kept": sum(g is not None and g <= 1e3 * ar.CONTACT_GAP for g in gaps.values()),
                "orientation_deg": m["orientation_deg"],
                "deepest_shape_mm": m["deepest_mm"],
                "deepest_held_mm": round(1e3 * deepest_held, 3),
                "template_read": template.nearest, "template_right": template_right,
                "reader_read": human.nearest, "reader_probability": round(human.probability, 3),
                "reader_right": reader_right,
                "shape_legible": not reasons, "not_legible": "; ".join(reasons),
                "legible": not reasons and template_right and reader_right,
            })
            print(f"{hand} {letter}: tips {m['tip_rms_mm']:.1f} mm, held {1e3 * deepest_held:.2f} mm, "
                  f"templates {template.nearest}, reader {human.nearest} {human.probability:.2f}, "
                  f"{'legible' if rows[-1]['legible'] else 'not legible'}", flush=True)
    return rows


def word_rows(hand: str, words: list[str], rate: float = WORD_RATE) -> list[dict]:
    """Each word spelled on the hand by the feedback zero point, self-collision on."""
    from sila_core.control import make_controller
    from sila_core.legibility import SPELLING_READOUT, spell_score
    from sila_core.motion.words import SpellingConfig, compose

    ctrl, env_config = make_controller("feedback")
    env_config = replace(env_config, sim=replace(env_config.sim, hand_model=hand, self_collision=True))
    rows = []
    for word in words:
        motion = compose(word, SpellingConfig(rate=rate), hand)
        r = spell_score(ctrl, motion, env_config, replace(SPELLING_READOUT, hand_model=hand))
        rows.append({"hand": hand, "word": word, "rate": rate, "score_per_2000": r.score_per_2000,
                     "letters": len(r.letters), "template_read": r.template_read_text,
                     "template_right_text": r.template_right_text, "template_cer_text": r.template_cer_text,
                     "reader_read": r.human_read_text, "reader_right_text": r.human_right_text,
                     "reader_cer_text": r.human_cer_text,
                     "deepest_contact_mm": round(1e3 * float(r.evaluation.trace.penetration.max()), 3)})
        print(f"{hand} {word!r} at {rate:g}/s: {r.score_per_2000:.1f}, templates read {rows[-1]['template_read']} "
              f"({r.template_right_text}/{len(r.letters)} of the text), reader {r.human_read_text}, deepest "
              f"{rows[-1]['deepest_contact_mm']:.2f} mm", flush=True)
    return rows


def plot(rows: list[dict], hands: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    letters = list(dict.fromkeys(r["letter"] for r in rows))
    grid = np.zeros((len(hands), len(letters)))
    by = {(r["hand"], r["letter"]): r for r in rows}
    fig, ax = plt.subplots(figsize=(14, 1.0 + 0.6 * len(hands)))
    for i, hand in enumerate(hands):
        for j, letter in enumerate(letters):
            r = by[(hand, letter)]
            grid[i, j] = 2 if r["legible"] else (1 if r["shape_legible"] else 0)
            ax.text(j, i, r["reader_read"], ha="center", va="center", fontsize=7)
    ax.imshow(grid, cmap=ListedColormap(["#e8a0a0", "#f2d48a", "#8fd18f"]), vmin=0, vmax=2, aspect="auto")
    ax.set_xticks(range(len(letters)), letters)
    ax.set_yticks(range(len(hands)), [f"{h} ({sum(by[(h, c)]['legible'] for c in letters)})" for h in hands])
    ax.set_title("legible (green), shape right but a reader misreads (yellow), shape not legible (red); "
                 "text: the letter the reader of real hands reads", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hands", nargs="+", default=list(HANDS), choices=HANDS)
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "robot_hands")
    ap.add_argument("--words", type=int, default=5, help="held-out words spelled beside the phrase (0: no words)")
    args = ap.parse_args()
    from sila_core.motion.wordlist import HELD_OUT

    rows = [r for hand in args.hands for r in hand_rows(hand)]
    words = [PHRASE, *HELD_OUT[: args.words]] if args.words > 0 else []
    spelled = [r for hand in args.hands for r in word_rows(hand, words)]
    args.out.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.Table.from_pylist(rows), args.out / "robot_hands.parquet")
    if spelled:
        pq.write_table(pa.Table.from_pylist(spelled), args.out / "robot_hands_words.parquet")
    plot(rows, args.hands, args.out / "robot_hands.png")
    print("\n| hand | legible | shape legible | templates right | reader right | tip RMS median (mm) | "
          "contacts kept | deepest held (mm) |")
    print("|---|---|---|---|---|---|---|---|")
    for hand in args.hands:
        sel = [r for r in rows if r["hand"] == hand]
        print(f"| {hand} | {sum(r['legible'] for r in sel)}/{len(sel)} | {sum(r['shape_legible'] for r in sel)} | "
              f"{sum(r['template_right'] for r in sel)} | {sum(r['reader_right'] for r in sel)} | "
              f"{np.median([r['tip_rms_mm'] for r in sel]):.1f} | "
              f"{sum(r['contacts_kept'] for r in sel)}/{sum(r['contacts_required'] for r in sel)} | "
              f"{max(r['deepest_held_mm'] for r in sel):.2f} |")
    if spelled:
        print(f"\n| hand | {PHRASE!r}: templates read | reader read | {len(words)} words at {WORD_RATE:g} letters/s: "
              "score | templates right vs the text | reader right vs the text | deepest contact (mm) |")
        print("|---|---|---|---|---|---|---|")
        for hand in args.hands:
            sel = [r for r in spelled if r["hand"] == hand]
            n = sum(r["letters"] for r in sel)
            print(f"| {hand} | `{sel[0]['template_read']}` | `{sel[0]['reader_read']}` | "
                  f"{np.mean([r['score_per_2000'] for r in sel]):.1f} | "
                  f"{sum(r['template_right_text'] for r in sel)}/{n} | "
                  f"{sum(r['reader_right_text'] for r in sel)}/{n} | "
                  f"{max(r['deepest_contact_mm'] for r in sel):.2f} |")
    print(f"wrote {args.out / 'robot_hands.parquet'} and {args.out / 'robot_hands.png'}")


if __name__ == "__main__":
    main()
