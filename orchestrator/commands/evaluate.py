"""`sila-orchestrate evaluate MOTION`: score the retargeting baseline (or a saved policy)."""

from __future__ import annotations

import argparse
import json

from sila_core.env import EnvConfig
from sila_core.evaluation import EvaluationResult, evaluate_retargeting
from sila_core.motion import load_motion
from sila_core.sim import SimConfig

NAME = "evaluate"
HELP = "Score retargeting (PD target = reference pose) or a saved policy on a motion over N steps."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("motion", help="motion file: SiLa Parquet or DeepMimic JSON")
    p.add_argument("--steps", type=int, default=2000, help="control steps (default 2000, the paper's)")
    p.add_argument("--kp", type=float, default=SimConfig.kp, help=f"PD position gain (default {SimConfig.kp})")
    p.add_argument("--kd", type=float, default=SimConfig.kd, help=f"PD velocity gain (default {SimConfig.kd})")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--policy", default=None, help="score this saved policy (DIR/model.zip from `train`) instead of retargeting")


def print_result(result: EvaluationResult, as_json: bool) -> None:
    if as_json:
        print(json.dumps({"motion": result.motion, "controller": result.controller, "steps": result.steps, **result.summary()}))
        return
    print(f"{result.controller} on {result.motion}: {result.total:.1f} / {result.steps} over {result.steps} steps")
    for term, value in result.term_sums.items():
        print(f"  {term:<13}{value:9.1f}")


def run(args: argparse.Namespace) -> int:
    motion = load_motion(args.motion)
    if getattr(args, "policy", None):
        # A policy is scored with the env config it was trained with (gains, action mode).
        from sila_core.training import evaluate_policy

        print_result(evaluate_policy(args.policy, motion, args.steps), args.json)
        return 0
    config = EnvConfig(sim=SimConfig(kp=args.kp, kd=args.kd))
    result = evaluate_retargeting(motion, args.steps, config)
    print_result(result, args.json)
    return 0
