"""Spelling benchmark: held-out words x rates x controllers, scored and read.

    python benchmarks/spelling.py                                   # 50 words, rates 2 4 6 8, 3 controllers
    python benchmarks/spelling.py --words 10 --controllers retargeting feedback
    python benchmarks/spelling.py --policy runs/spell/model.zip     # adds a trained policy's column
    python benchmarks/spelling.py --distance angles                 # read by the calibrated angles
    python benchmarks/spelling.py --hand-model human23              # the human-range hand
    python benchmarks/spelling.py --controllers feedback --feedback-gains 2 3 5 6   # the zero point's gain

For each word (sila_core.motion.wordlist.HELD_OUT, never used for training), rate and controller
it composes the word, runs the simulated hand over the word's whole duration, and reports the score
per 2000 steps (mean reward per step x 2000), the letters read right at their holds, the
character error rate, and the deepest the hand pressed into itself (self-collision on). Letters
are read by the templates against twin classes (V held as U is right), by the templates against
the text itself, and by the letter reader trained on real signers (sila_core.reader) against the
text. Everything is deterministic: a rerun gives the same table.

Writes OUT/spelling_words.parquet (one row per word, rate and controller), OUT/spelling.csv (the
summary) and OUT/spelling.png (score and error rate against rate, one line per controller).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing
import statistics
from dataclasses import replace
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

REPO = Path(__file__).resolve().parents[1]
CONTROLLER_NAMES = ("retargeting", "feedback", "lookahead")


def score_word(word: str, rate: float, controller: str, policy: str | None, distance: str = "fingertips",
               hand: str = "paper15") -> dict:
    from sila_core.control import make_controller
    from sila_core.legibility import SPELLING_READOUT, spell_score
    from sila_core.motion.words import SpellingConfig, compose

    motion = compose(word, SpellingConfig(rate=rate), hand)
    if controller == "policy":
        from sila_core.learning import load_policy

        ctrl = load_policy(policy)
        env_config = ctrl.env_config
    else:
        name, _, gain = controller.partition("@")  # "feedback@3": the feedback zero point at gain 3
        ctrl, env_config = make_controller(name)
        env_config = replace(env_config, sim=replace(env_config.sim, hand_model=hand))
        if gain:
            env_config = replace(env_config, feedback_gain=float(gain))
    result = spell_score(ctrl, motion, env_config, replace(SPELLING_READOUT, distance=distance, hand_model=hand))
    return {"word": word, "rate": rate, "controller": controller, "steps": result.evaluation.steps,
            "score_per_2000": result.score_per_2000, "letters": len(result.letters),
            "letters_correct": result.letters_correct, "cer": result.character_error_rate,
            "read": result.read_text,
            "template_right_text": result.template_right_text, "template_cer_text": result.template_cer_text,
            "human_read": result.human_read_text, "human_right_text": result.human_right_text,
            "human_cer_text": result.human_cer_text,
            "deepest_contact_mm": 1e3 * float(result.evaluation.trace.penetration.max())}


def summarise(rows: list[dict]) -> list[dict]:
    out = []
    for controller in dict.fromkeys(r["controller"] for r in rows):
        for rate in sorted({r["rate"] for r in rows}):
            sel = [r for r in rows if r["controller"] == controller and r["rate"] == rate]
            if not sel:
                continue
            out.append({
                "controller": controller, "rate": rate, "words": len(sel),
                "score_mean": statistics.fmean(r["score_per_2000"] for r in sel),
                "score_min": min(r["score_per_2000"] for r in sel),
                "letter_accuracy": sum(r["letters_correct"] for r in sel) / sum(r["letters"] for r in sel),
                "cer_mean": statistics.fmean(r["cer"] for r in sel),
                "template_text_accuracy": sum(r["template_right_text"] for r in sel) / sum(r["letters"] for r in sel),
                "template_cer_text_mean": statistics.fmean(r["template_cer_text"] for r in sel),
                "human_text_accuracy": sum(r["human_right_text"] for r in sel) / sum(r["letters"] for r in sel),
                "human_cer_text_mean": statistics.fmean(r["human_cer_text"] for r in sel),
                # How far the hand pressed into itself (self-collision on): the deepest over the words,
                # and the fraction of words beyond the 0.5 mm tolerance of the shapes.
                "deepest_contact_mm": max(r["deepest_contact_mm"] for r in sel),
                "words_over_tolerance": sum(r["deepest_contact_mm"] > 0.5 for r in sel) / len(sel),
            })
    return out


def beats(rows: list[dict], a: str, b: str) -> dict[float, float]:
    """Per rate, the fraction of words on which controller `a` scores above `b`."""
    key = {(r["controller"], r["word"], r["rate"]): r["score_per_2000"] for r in rows}
    out = {}
    for rate in sorted({r["rate"] for r in rows}):
        words = [w for (c, w, x) in key if c == a and x == rate and (b, w, x) in key]
        if words:
            out[rate] = sum(key[(a, w, rate)] > key[(b, w, rate)] for w in words) / len(words)
    return out


def plot(summary: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for controller in dict.fromkeys(s["controller"] for s in summary):
        sel = [s for s in summary if s["controller"] == controller]
        ax1.plot([s["rate"] for s in sel], [s["score_mean"] for s in sel], marker="o", label=controller)
        ax2.plot([s["rate"] for s in sel], [s["cer_mean"] for s in sel], marker="o", label=controller)
    ax1.set(xlabel="letters per second", ylabel="score per 2000 steps (mean over words)")
    ax2.set(xlabel="letters per second", ylabel="character error rate (mean over words)")
    ax1.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    from sila_core.motion.wordlist import HELD_OUT

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--words", type=int, default=50, help="how many held-out words (default all 50)")
    ap.add_argument("--rates", type=float, nargs="+", default=[2.0, 4.0, 6.0, 8.0])
    ap.add_argument("--controllers", nargs="+", default=list(CONTROLLER_NAMES), choices=CONTROLLER_NAMES)
    ap.add_argument("--policy", default=None, help="a policy zip: adds a 'policy' controller")
    ap.add_argument("--feedback-gains", type=float, nargs="*", default=[],
                    help="also the feedback zero point at these gains (controllers 'feedback@G'; feedback is gain 4)")
    ap.add_argument("--jobs", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--distance", choices=("fingertips", "angles"), default="fingertips",
                    help="the read-out's distance (default fingertips, as sila_core.legibility reads)")
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "spelling")
    ap.add_argument("--hand-model", choices=("paper15", "human23"), default="paper15",
                    help="the hand that spells (default paper15; human23 reads by fingertips only)")
    args = ap.parse_args()
    words = HELD_OUT[: args.words]
    controllers = (list(args.controllers) + [f"feedback@{g:g}" for g in args.feedback_gains]
                   + (["policy"] if args.policy else []))
    jobs = [(w, r, c, args.policy, args.distance, args.hand_model) for c in controllers for r in args.rates for w in words]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs, mp_context=ctx) as pool:
        rows = list(pool.map(score_word, *zip(*jobs, strict=True), chunksize=4))
    args.out.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.Table.from_pylist(rows), args.out / "spelling_words.parquet")
    summary = summarise(rows)
    pa_summary = pa.Table.from_pylist(summary)
    import pyarrow.csv as pacsv

    pacsv.write_csv(pa_summary, args.out / "spelling.csv")
    plot(summary, args.out / "spelling.png")
    print(f"hand model {args.hand_model}; {len(words)} held-out words; score per 2000 steps; letters read right ({args.distance} read-out); "
          "character error rate\n")
    print("| controller | letters/s | score mean | score min | letters read right (twins) | CER (twins) | "
          "templates vs text: right | CER | reader of real hands vs text: right | CER | deepest contact (mm) | "
          "words > 0.5 mm |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summary:
        print(f"| {s['controller']} | {s['rate']:g} | {s['score_mean']:.1f} | {s['score_min']:.1f} | "
              f"{100 * s['letter_accuracy']:.1f}% | {s['cer_mean']:.3f} | {100 * s['template_text_accuracy']:.1f}% | "
              f"{s['template_cer_text_mean']:.3f} | {100 * s['human_text_accuracy']:.1f}% | {s['human_cer_text_mean']:.3f} | "
              f"{s['deepest_contact_mm']:.2f} | {100 * s['words_over_tolerance']:.0f}% |")
    for other in [c for c in controllers if c != "retargeting"]:
        frac = beats(rows, other, "retargeting")
        if frac:
            print(f"\n{other} beats retargeting on: " + ", ".join(f"{100 * v:.0f}% of words at {k:g}/s" for k, v in frac.items()))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
