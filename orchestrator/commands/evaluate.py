"""`sila-orchestrate evaluate MOTION`: score the retargeting baseline (or a saved policy)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from orchestrator.inputs import (
    GAIN_MAX,
    add_hand_model_argument,
    check_policy,
    check_score,
    hand_for,
    load_motion_file,
    number,
)
from sila_core.env import EnvConfig
from sila_core.errors import ConfigError
from sila_core.evaluation import EvaluationResult, evaluate_lookahead, evaluate_retargeting
from sila_core.sim import SimConfig
from sila_core.util.io import check_output_file

NAME = "evaluate"
HELP = "Score retargeting (PD target = reference pose), the lookahead reference or a saved policy on a motion."

# Controllers that need no training. lookahead is a reference point, not a policy: it searches the
# simulator itself each step for the target that lands on the next reference pose.
CONTROLLERS = {"retargeting": evaluate_retargeting, "lookahead": evaluate_lookahead}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("motion", help="motion file: SiLa Parquet or DeepMimic JSON")
    p.add_argument("--steps", type=number(1, 100_000, integer=True), default=2000,
                   help="control steps (default 2000, the paper's)")
    p.add_argument("--kp", type=number(0, GAIN_MAX), default=SimConfig.kp, help=f"PD position gain (default {SimConfig.kp})")
    p.add_argument("--kd", type=number(0, GAIN_MAX), default=SimConfig.kd, help=f"PD velocity gain (default {SimConfig.kd})")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--record", metavar="FILE.rrd", default=None,
                   help="also write a Rerun recording of the episode (open it with `sila-orchestrate view FILE.rrd`)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output file instead of refusing")
    p.add_argument("--policy", default=None, help="score this saved policy (DIR/model.zip from `train`) instead of retargeting")
    p.add_argument("--controller", choices=sorted(CONTROLLERS), default="retargeting",
                   help="without --policy: retargeting (the paper's baseline, default) or lookahead (the one-step "
                        "lookahead reference, ~5x slower)")
    add_hand_model_argument(p, "the motion's own, paper15 for the authors' files")


def print_result(result: EvaluationResult, as_json: bool) -> None:
    if as_json:
        # allow_nan=False: NaN is not JSON; check_score has already refused it.
        print(json.dumps({"motion": result.motion, "controller": result.controller, "steps": result.steps,
                          **result.summary()}, allow_nan=False))
        return
    print(f"{result.controller} on {result.motion}: {result.total:.1f} / {result.steps} over {result.steps} steps")
    for term, value in result.term_sums.items():
        print(f"  {term:<13}{value:9.1f}")


def run(args: argparse.Namespace) -> int:
    policy = getattr(args, "policy", None)
    record = None
    if getattr(args, "record", None):  # a bad path fails before the episode
        record = check_output_file(args.record, "--record", (".rrd",), overwrite=getattr(args, "overwrite", False),
                                   inputs=(args.motion, *([policy] if policy else [])), error=ConfigError)
    controller = getattr(args, "controller", "retargeting")
    if policy and controller != "retargeting":
        raise ConfigError(f"--controller {controller}: a saved policy is its own controller; give --policy or --controller")
    motion = load_motion_file(args.motion)
    hand = hand_for(getattr(args, "hand_model", None), motion.hand_model, f"motion {args.motion}")
    if policy:
        # A policy is scored with the env config it was trained with (gains, action mode).
        from sila_core.learning import evaluate_policy

        check_policy(policy)
        result = evaluate_policy(policy, motion, args.steps)
        check_score(result, str(args.motion))
        print_result(result, args.json)
        if record is not None:
            _save_recording(result, record, policy=str(policy), motion_file=str(args.motion))
        return 0
    config = EnvConfig(sim=SimConfig(kp=args.kp, kd=args.kd, hand_model=hand))
    result = CONTROLLERS[controller](motion, args.steps, config)
    check_score(result, str(args.motion))
    print_result(result, args.json)
    if record is not None:
        _save_recording(result, record, algorithm=controller, env_config=config, motion_file=str(args.motion))
    return 0


def _save_recording(result: EvaluationResult, path: Path, **metadata: Any) -> None:
    from orchestrator.recordings import evaluation_metadata, write_evaluation_recording

    # seed 0: the evaluation protocol always resets with seed 0 at phase 0.
    meta = evaluation_metadata(result, seed=0, **metadata)
    # stderr, so that --json output on stdout stays one JSON object.
    print(f"recording: {write_evaluation_recording(result, path, meta)}", file=sys.stderr)
