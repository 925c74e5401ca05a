"""PPO `fast` with other learners, the same env: learning curves per env step over seeds.

A design is a network and an update schedule, optionally followed by `async` (the rollouts collected
in a worker process during the update before, TrainConfig.async_rollouts):
  tanh-64   the per-joint actor 64/64 and the critic 256/256, tanh (`fast` PPO before its 32/32 ReLU learner)
  relu-32   the per-joint actor 32/32 and the critic 128/128, ReLU
  e5        8 envs x 512 steps per rollout, 5 epochs of 256-sample minibatches (`fast` PPO)
  e5-16     16 envs x 256 steps (the same 4096 transitions per rollout), 5 epochs of 256
  e3-16     16 envs x 256 steps, 3 epochs of 512 (24 minibatch updates per rollout, not 80)
Everything else is `TrainConfig.from_preset("ppo", "fast")`: the residual env, rewards, features,
the learning-rate anneal, the evaluation (2000 steps, deterministic). The budgets are env steps, so
the scores are deterministic; the steps/s columns are the host's. Prints, per design, the score at
each evaluation (median and min-max over seeds) and the median training rate.

    python benchmarks/ppo_learner_size.py [--letter A] [--seeds 0 1 2] [--steps 200000]
        [--designs "tanh-64 e5" "relu-32 e5" "relu-32 e5 async"] [--jobs 2]

Writes OUT/curves.parquet (every evaluation of every run) and OUT/runs.parquet (one row per run).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing
import statistics
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

REPO = Path(__file__).resolve().parents[1]
DEFAULT_MOTIONS = REPO.parent / "shared" / "data" / "deepmimic_motions"

NETWORKS: dict[str, dict] = {
    "tanh-64": {"activation": "tanh", "per_joint_actor": (64, 64), "hidden_sizes": (256, 256)},
    "relu-32": {"activation": "relu", "per_joint_actor": (32, 32), "hidden_sizes": (128, 128)},
}
SCHEDULES: dict[str, dict] = {
    "e5": {"n_envs": 8, "algo_params": {"n_steps": 512, "batch_size": 256, "n_epochs": 5}},
    "e5-16": {"n_envs": 16, "algo_params": {"n_steps": 256, "batch_size": 256, "n_epochs": 5}},
    "e3-16": {"n_envs": 16, "algo_params": {"n_steps": 256, "batch_size": 512, "n_epochs": 3}},
}


def design_overrides(design: str) -> dict:
    """The TrainConfig overrides of a design, "network schedule [async]"."""
    parts = design.split()
    net, schedule, loop = (parts + ["", ""])[0], (parts + ["", ""])[1], parts[2:]
    if net not in NETWORKS or schedule not in SCHEDULES or loop not in ([], ["async"]):
        raise SystemExit(f"design: {design!r}, expected 'NETWORK SCHEDULE' or 'NETWORK SCHEDULE async' with a network "
                         f"of {', '.join(NETWORKS)} and a schedule of {', '.join(SCHEDULES)}")
    return {**NETWORKS[net], **SCHEDULES[schedule], "async_rollouts": loop == ["async"]}


def run(design: str, motion_path: str, seed: int, steps: int, eval_every: int) -> list[dict]:
    import torch

    from sila_core.learning import TrainConfig, train
    from sila_core.motion import load_motion

    torch.set_num_threads(1)
    config = TrainConfig.from_preset("ppo", "fast", seed=seed, total_steps=steps, eval_every=eval_every,
                                     checkpoint_best=False, **design_overrides(design))
    with tempfile.TemporaryDirectory() as out:
        result = train(config, load_motion(Path(motion_path)), Path(out))
    return [{"design": design, "seed": seed, "steps": c.steps, "wall_seconds": c.wall_seconds,
             "train_seconds": c.wall_seconds - c.eval_seconds, "score": c.reward} for c in result.curve]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--letter", default="A")
    ap.add_argument("--motion-dir", type=Path, default=DEFAULT_MOTIONS)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--eval-every", type=int, default=20_000)
    ap.add_argument("--designs", nargs="+", default=["tanh-64 e5", "relu-32 e5"])
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time, one core each")
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "ppo_learner_size")
    args = ap.parse_args()
    for design in args.designs:
        design_overrides(design)
    motion = args.motion_dir / f"{args.letter}.txt"
    if not motion.is_file():
        raise SystemExit(f"motion: {motion} not found, expected the authors' motions (--motion-dir)")
    jobs = [(d, str(motion), s, args.steps, args.eval_every) for s in args.seeds for d in args.designs]
    rows: list[dict] = []
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(args.jobs, mp_context=ctx) as pool:
        for curve in pool.map(run, *zip(*jobs, strict=True)):
            rows += curve
            last = curve[-1]
            print(f"  {last['design']} seed {last['seed']}: {last['score']:.2f} at {last['steps']} steps, "
                  f"{last['steps'] / last['train_seconds']:.0f} env steps/s", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.Table.from_pylist(rows), args.out / "curves.parquet")
    runs = []
    for design in args.designs:
        for seed in args.seeds:
            curve = [r for r in rows if r["design"] == design and r["seed"] == seed]
            runs.append({"design": design, "seed": seed, "final": curve[-1]["score"], "best": max(r["score"] for r in curve),
                         "steps_per_s": curve[-1]["steps"] / curve[-1]["train_seconds"]})
    pq.write_table(pa.Table.from_pylist(runs), args.out / "runs.parquet")
    steps = sorted({r["steps"] for r in rows})
    print(f"\nletter {args.letter}, seeds {args.seeds}: score median (min-max)")
    print(f"{'steps':>8} " + " ".join(f"{d:>28}" for d in args.designs))
    for st in steps:
        cells = []
        for design in args.designs:
            v = [r["score"] for r in rows if r["design"] == design and r["steps"] == st]
            cells.append(f"{statistics.median(v):.2f} ({min(v):.2f}-{max(v):.2f})")
        print(f"{st:>8} " + " ".join(f"{c:>28}" for c in cells))
    for design in args.designs:
        rate = statistics.median(r["steps_per_s"] for r in runs if r["design"] == design)
        print(f"{design}: median {rate:.0f} env steps/s in training (evaluations excluded)")


if __name__ == "__main__":
    main()
