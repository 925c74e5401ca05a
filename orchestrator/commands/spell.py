"""`sila-orchestrate spell TEXT`: compose a fingerspelled word, have the simulated hand sign it,
and print its score and what a reader sees at each letter."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from orchestrator.inputs import add_hand_model_argument, check_policy, check_score, hand_for
from sila_core.control import CONTROLLERS, make_controller
from sila_core.errors import ConfigError
from sila_core.legibility import SPELLING_READOUT, SpellingResult, spell_score
from sila_core.motion.readout import ReadoutConfig
from sila_core.motion.words import FLUENT_RATE, TEACHING_RATE, SpellingConfig, compose
from sila_core.util.io import check_output_file

NAME = "spell"
HELP = "Fingerspell a word with the simulated hand: its score per 2000 steps and the letters a reader sees."

def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("text", help="letters A-Z, digits 0-9 and spaces, e.g. \"HELLO WORLD\"")
    p.add_argument("--rate", type=float, default=FLUENT_RATE,
                   help=f"letters per second (default {FLUENT_RATE:g}, a fluent signer; {TEACHING_RATE:g} to teach)")
    p.add_argument("--hold-fraction", type=float, default=SpellingConfig.hold_fraction,
                   help="part of each letter's time spent holding the shape (default 0.5)")
    p.add_argument("--controller", choices=sorted(CONTROLLERS), default="feedback",
                   help="without --policy: retargeting, feedback (default) or lookahead")
    p.add_argument("--policy", type=Path, default=None, help="a policy zip from `sila-orchestrate train` instead")
    p.add_argument("--out", type=Path, default=None, help="also save the composed motion (FILE.parquet)")
    p.add_argument("--record", metavar="FILE.rrd", default=None, help="write a Rerun recording of the episode")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_hand_model_argument(p, "a policy's own, else paper15")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output file instead of refusing")


def run(args: argparse.Namespace) -> int:
    if args.policy is not None and args.controller != "feedback":
        raise ConfigError(f"--controller {args.controller}: a saved policy is its own controller; give --policy or --controller")
    config = SpellingConfig(rate=args.rate, hold_fraction=args.hold_fraction)
    policy_hand = None
    if args.policy is not None:
        from sila_core.learning import load_policy

        check_policy(args.policy)
        policy = load_policy(args.policy)
        policy_hand = policy.env_config.sim.hand_model
    hand = hand_for(args.hand_model, policy_hand, f"policy {args.policy}")
    motion = compose(args.text, config, hand)
    inputs = (args.policy,) if args.policy is not None else ()
    record = None
    if args.record:
        record = check_output_file(args.record, "--record", (".rrd",), overwrite=args.overwrite, inputs=inputs,
                                   error=ConfigError)
    if args.out is not None:
        check_output_file(args.out, "--out", (".parquet",), overwrite=args.overwrite, inputs=inputs, error=ConfigError)
    if args.policy is not None:
        controller = policy
        env_config = controller.env_config
        label = str(args.policy)
    else:
        controller, env_config = make_controller(args.controller)
        env_config = replace(env_config, sim=replace(env_config.sim, hand_model=hand))
        label = args.controller
    result = spell_score(controller, motion, env_config, ReadoutConfig(distance="fingertips", hand_model=hand))
    check_score(result.evaluation, repr(args.text))
    if args.out is not None:
        motion.save(args.out)
    _print(result, args.text, label, args.json)
    if record is not None:
        _record(result, record, args.text, label, motion.metadata.get("moves"))
    return 0


def _print(result: SpellingResult, text: str, label: str, as_json: bool) -> None:
    if as_json:
        print(json.dumps({
            "text": text, "controller": label, "steps": result.evaluation.steps,
            "score_per_2000": result.score_per_2000, "letters": len(result.letters),
            "letters_correct": result.letters_correct, "character_error_rate": result.character_error_rate,
            "read": result.read_text, "expected": result.expected_text,
            # Against the text itself, not against twin classes: by the templates and by the
            # reader trained on real signers.
            "text_classes": result.text_classes,
            "templates": {"read": result.template_read_text, "letters_right": result.template_right_text,
                          "character_error_rate": result.template_cer_text},
            "human": {"read": result.human_read_text, "letters_right": result.human_right_text,
                      "character_error_rate": result.human_cer_text},
        }))
        return
    print(f"{label} spells {text!r}: {result.score_per_2000:.1f} per 2000 steps over {result.evaluation.steps} steps")
    print(f"  read {result.read_text!r} (expected classes {result.expected_text!r}): "
          f"{result.letters_correct}/{len(result.letters)} letters, character error rate {result.character_error_rate:.3f}")
    n = len(result.letters)
    print(f"  against the text {result.text_classes!r}: templates {result.template_right_text}/{n} "
          f"(error rate {result.template_cer_text:.3f}); reader of real hands read {result.human_read_text!r}, "
          f"{result.human_right_text}/{n} (error rate {result.human_cer_text:.3f})")
    unit = SPELLING_READOUT.unit
    for r in result.letters:
        mark = "ok" if r.correct else "MISREAD"
        human = f"; reader {r.human_read} (p {r.human.probability:.2f})" if r.human is not None else ""
        print(f"  {r.hold.char} at {r.hold.start:.2f}-{r.hold.end:.2f} s: read {r.read} "
              f"({r.reading.distance:.3g} {unit}; next {r.reading.runner_up} {r.reading.runner_up_distance:.3g} {unit}) {mark}"
              f"{human}{'' if r.human_right_text else ' (reader: MISREAD)'}")


def _record(result: SpellingResult, path: Path, text: str, label: str, moves_json: str | None) -> None:
    from orchestrator.recordings import SPELLING_ENTITY, evaluation_metadata, write_evaluation_recording

    def step(t: float) -> int:  # the control step that ends nearest time t (step k ends at trace.time[k - 1])
        return int(np.abs(result.evaluation.trace.time - t).argmin()) + 1

    signed = [(step(r.hold.start), f"signing {r.hold.char}") for r in result.letters]
    read = [(step(r.hold.end), f"read {r.read} ({r.reading.distance:.3g} {SPELLING_READOUT.unit})"
             + ("" if r.correct else f", expected {r.expected}")) for r in result.letters]
    meta = evaluation_metadata(result.evaluation, seed=0, algorithm=label, text=text,
                               score_per_2000=result.score_per_2000, read=result.read_text)
    # The composer's moves between shapes (straight or a detour around the hand) where each begins.
    moves = [(step(start), f"{name}: {kind}, overlap {overlap:.2f} mm, clearance {clearance:.2f} mm, margin {margin:g} mm")
             for name, start, _, kind, overlap, clearance, margin in json.loads(moves_json or "[]")]
    events = {f"{SPELLING_ENTITY}/signed": signed, f"{SPELLING_ENTITY}/read": read, f"{SPELLING_ENTITY}/moves": moves}
    print(f"recording: {write_evaluation_recording(result.evaluation, path, meta, events)}", file=sys.stderr)
