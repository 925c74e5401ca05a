"""Learning benchmark: PPO and SAC (`fast` preset) on the authors' letters, Table-II shaped.

For each letter, algorithm and seed, one training runs for a wall-clock budget (--minutes),
evaluated with the fixed 2000-step protocol every --eval-every env steps. The table gives, per
letter: retargeting; the one-step lookahead controller (a reference, not a policy: the PD
target that lands each joint on the next reference pose, found on the simulator); per algorithm the score at the budget (the last evaluation that finished
within it: model.zip; median and min-max over seeds), the best evaluation within the budget
(best_model.zip, which train() keeps; median), the score at 2 minutes (median); env steps and wall seconds to first beat retargeting and to close half
of the gap to 2000 (median over seeds, '-' where a seed never got there: then the median
counts it as never); training steps/s. Wall seconds include the periodic evaluations.

    python benchmarks/learning.py                       # the full benchmark: hours
    python benchmarks/learning.py --letters A --seeds 0 --minutes 5 --algos ppo
    python benchmarks/learning.py --jobs 2              # two runs at a time, one core each
    python benchmarks/learning.py --jobs 2 --resume     # go on with the runs an earlier sitting left
    python benchmarks/learning.py --self-collision off  # the fingers free to pass through each other

Each run trains in one process with one torch thread (the fast presets step their envs in
process), so on a 2-core machine --jobs 2 halves the benchmark's time without sharing a core.

Writes artifacts/benchmarks/learning_table.parquet (the printed table), learning_runs.parquet
(one row per run) and learning_curves.parquet (every evaluation of every run).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import json
import math
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from sila_core.env import EnvConfig
from sila_core.errors import SiLaError
from sila_core.evaluation import evaluate_lookahead, evaluate_retargeting
from sila_core.learning import ALGOS, CurvePoint, TrainConfig, train
from sila_core.motion import load_motion
from sila_core.sim import SimConfig
from sila_core.util.io import git_commit

REPO = Path(__file__).resolve().parents[1]
DEFAULT_MOTIONS = REPO.parent / "shared" / "data" / "deepmimic_motions"
EARLY_SECONDS = 120.0  # the "@2min" column: how early a policy passes retargeting


def _arrow_table(rows: list[dict]) -> pa.Table:
    """pyarrow takes the columns from the first row only; a letter without SAC runs would drop
    every SAC column. Use the union of the rows' keys, missing values as nulls."""
    names = list(dict.fromkeys(k for r in rows for k in r))
    return pa.Table.from_pylist([{k: r.get(k) for k in names} for r in rows])


def motion_file(folder: Path, letter: str) -> Path:
    """<letter>.txt (the authors' DeepMimic files), else <letter>.parquet (SiLa's, e.g.
    --motion-dir sila_core/motion/shipped)."""
    txt = folder / f"{letter}.txt"
    return txt if txt.is_file() or not (folder / f"{letter}.parquet").is_file() else folder / f"{letter}.parquet"


def first_reaching(curve: list[CurvePoint], level: float) -> CurvePoint | None:
    # Step 0 is the untrained policy: it never counts as reaching a level (the "untrained" column
    # gives its score), so the steps and seconds are those of learning.
    return next((c for c in curve if c.steps > 0 and c.reward > level), None)


def score_at(curve: list[CurvePoint], seconds: float) -> float:
    """The last evaluation finished within `seconds` of wall time."""
    done = [c for c in curve if c.wall_seconds <= seconds]
    return done[-1].reward if done else float("nan")


def run_config(algo: str, seed: int, args: argparse.Namespace) -> TrainConfig:
    overrides: dict = {"n_envs": args.n_envs} if args.n_envs else {}
    return TrainConfig.from_preset(
        algo, args.preset, seed=seed, total_steps=args.max_steps, eval_every=args.eval_every,
        env={"sim": {"self_collision": args.self_collision == "on"}}, **overrides
    )


def controller_env(args: argparse.Namespace) -> EnvConfig:
    """The env the retargeting and lookahead columns are scored in: the paper's, with the run's contact."""
    return EnvConfig(sim=SimConfig(self_collision=args.self_collision == "on"))


def config_sha(config: TrainConfig) -> str:
    """Names a run's resolved config: --resume reuses a stored run only if this matches."""
    return hashlib.sha256(json.dumps(config.to_dict(), sort_keys=True).encode()).hexdigest()[:16]


def run_folder(args: argparse.Namespace, letter: str, algo: str, seed: int) -> Path:
    """Where a run's model, config.json and curve go (train's output folder)."""
    contact = "" if args.self_collision == "on" else "-no-contact"
    return args.out / "learning_runs" / f"{letter}-{algo}-{args.preset}{contact}-s{seed}"


def run_one(letter: str, algo: str, seed: int, retarget: float, args: argparse.Namespace) -> tuple[dict, list[dict]]:
    budget = args.minutes * 60.0
    motion = load_motion(motion_file(args.motion_dir, letter))
    config = run_config(algo, seed, args)
    # Stop at the first evaluation past the wall-clock budget.
    result = train(config, motion, run_folder(args, letter, algo, seed),
                   on_evaluation=lambda p: p.wall_seconds >= budget)
    row, curve = summarise(letter, algo, seed, result.curve, retarget, budget)
    row.update({"minutes": args.minutes, "config_sha": config_sha(config), "git_commit": args.git_commit})
    return row, curve


def summarise(letter: str, algo: str, seed: int, curve: list[CurvePoint], retarget: float,
              budget_s: float) -> tuple[dict, list[dict]]:
    # A run ends at its first evaluation past the budget; that one does not count as "within".
    within = [c for c in curve if c.wall_seconds <= budget_s] or curve[:1]
    half = retarget + 0.5 * (2000.0 - retarget)
    beat, closed = first_reaching(within, retarget), first_reaching(within, half)
    last, final = curve[-1], within[-1]
    train_s = last.wall_seconds - last.eval_seconds
    row = {
        "letter": letter, "algo": algo, "seed": seed, "retargeting": retarget,
        # The untrained policy (step 0): in residual mode the action's zero point, retargeting or,
        # with env.feedback_gain, the proportional correction; "final" minus it is what learning added.
        "untrained": curve[0].reward if curve[0].steps == 0 else None,
        "final": final.reward, "final_steps": final.steps, "final_seconds": final.wall_seconds,
        "at_2min": score_at(curve, EARLY_SECONDS), "best": max(c.reward for c in within),
        "beat_steps": beat.steps if beat else None, "beat_seconds": beat.wall_seconds if beat else None,
        "half_steps": closed.steps if closed else None, "half_seconds": closed.wall_seconds if closed else None,
        "steps_per_s": last.steps / train_s if train_s > 0 else float("nan"),
    }
    curves = [{"letter": letter, "algo": algo, "seed": seed, "steps": c.steps, "wall_seconds": c.wall_seconds,
               "reward": c.reward} for c in curve]
    return row, curves


def _median_or_never(values: list[float | None]) -> float | None:
    """Median where 'never' (None) sorts above every number; None if the median is 'never'."""
    keyed = sorted(values, key=lambda v: math.inf if v is None else v)
    n = len(keyed)
    mid = keyed[(n - 1) // 2 : n // 2 + 1]
    if any(v is None for v in mid):
        return None
    return float(statistics.fmean(mid))


def table_rows(runs: list[dict], algos: list[str], lookahead: dict[str, float] | None = None) -> list[dict]:
    rows = []
    for letter in dict.fromkeys(r["letter"] for r in runs):
        row: dict = {"letter": letter}
        if lookahead and letter in lookahead:
            row["lookahead"] = lookahead[letter]
        for algo in algos:
            rs = [r for r in runs if r["letter"] == letter and r["algo"] == algo]
            if not rs:
                continue
            row["retargeting"] = rs[0]["retargeting"]
            finals = [r["final"] for r in rs]
            early = [r["at_2min"] for r in rs]
            row[f"{algo}_median"] = statistics.median(finals)
            row[f"{algo}_min"], row[f"{algo}_max"] = min(finals), max(finals)
            row[f"{algo}_2min_median"] = statistics.median(early)
            untrained = [r.get("untrained") for r in rs]
            row[f"{algo}_untrained_median"] = None if None in untrained else statistics.median(untrained)
            # best_model.zip: the best evaluation within the budget (train() keeps that checkpoint).
            row[f"{algo}_best_median"] = statistics.median([r["best"] for r in rs])
            for key in ("beat_steps", "beat_seconds", "half_steps", "half_seconds"):
                row[f"{algo}_{key}"] = _median_or_never([r[key] for r in rs])
            row[f"{algo}_steps_per_s"] = statistics.median([r["steps_per_s"] for r in rs])
            row[f"{algo}_seeds"] = len(rs)
        rows.append(row)
    return rows


def _fmt(v: float | None, spec: str = ".0f") -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def print_table(rows: list[dict], algos: list[str], minutes: float) -> str:
    head = ["letter", "retargeting", "1-step lookahead"]
    for a in algos:
        A = a.upper()
        head += [f"{A} untrained", f"{A} @{minutes:g}min median (min-max)", f"{A} best ckpt", f"{A} @2min", f"{A} >retarget steps / s",
                 f"{A} half-gap steps / s", f"{A} steps/s"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["letter"], f"{r['retargeting']:.1f}", _fmt(r.get("lookahead"), ".1f")]
        for a in algos:
            if f"{a}_median" not in r:
                cells += ["-"] * 7
                continue
            cells += [
                _fmt(r.get(f"{a}_untrained_median"), ".1f"),
                f"{r[f'{a}_median']:.1f} ({r[f'{a}_min']:.1f}-{r[f'{a}_max']:.1f})",
                _fmt(r.get(f"{a}_best_median"), ".1f"),
                _fmt(r[f"{a}_2min_median"], ".1f"),
                f"{_fmt(r[f'{a}_beat_steps'])} / {_fmt(r[f'{a}_beat_seconds'])}",
                f"{_fmt(r[f'{a}_half_steps'])} / {_fmt(r[f'{a}_half_seconds'])}",
                _fmt(r[f"{a}_steps_per_s"]),
            ]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    print(text, flush=True)
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--letters", nargs="+", default=list("ABCDEF"))
    ap.add_argument("--algos", nargs="+", default=list(ALGOS), choices=ALGOS)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--minutes", type=float, default=10.0, help="wall-clock budget per run (default 10)")
    ap.add_argument("--eval-every", type=int, default=10_000, help="env steps between evaluations (default 10000)")
    ap.add_argument("--n-envs", type=int, default=None, help="override the preset's number of envs")
    ap.add_argument("--preset", default="fast", choices=["fast", "paper", "paper-tuned"])
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time, each in its own process (default 1)")
    ap.add_argument("--max-steps", type=int, default=5_000_000, help="step cap per run (the budget usually ends it)")
    ap.add_argument("--self-collision", choices=("on", "off"), default="on",
                    help="the hand's self-collision in training and scoring (default on)")
    ap.add_argument("--motion-dir", type=Path, default=DEFAULT_MOTIONS)
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks")
    ap.add_argument("--resume", action="store_true",
                    help="keep the runs already in --out whose config and --minutes match, train only the rest")
    ap.add_argument("--retabulate", action="store_true",
                    help="rebuild and print the table from the Parquet files in --out, training nothing")
    args = ap.parse_args()
    # The commit the benchmark starts from: worker processes keep the code they imported then,
    # whatever is committed while it runs.
    args.git_commit = git_commit()
    if args.retabulate:
        retabulate(args)
        return

    args.out.mkdir(parents=True, exist_ok=True)
    runs: list[dict] = []
    curves: list[dict] = []
    t0 = time.perf_counter()
    retargets = {L: evaluate_retargeting(load_motion(motion_file(args.motion_dir, L)), env_config=controller_env(args)).total
                 for L in args.letters}
    all_jobs = [(L, algo, seed) for L in args.letters for algo in args.algos for seed in args.seeds]
    if args.resume:
        runs, curves = stored_runs(args, all_jobs)
    done = {(r["letter"], r["algo"], r["seed"]) for r in runs}  # selected, reused, or carried through
    jobs = [job for job in all_jobs if job not in done]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs, mp_context=ctx) as pool:
        futures = {pool.submit(run_one, L, algo, seed, retargets[L], args): (L, algo, seed)
                   for L, algo, seed in jobs}
        for future in concurrent.futures.as_completed(futures):
            (letter, algo, seed), (row, curve) = futures[future], future.result()
            runs.append(row)
            curves += curve
            print(f"{letter} {algo} seed {seed}: retargeting {row['retargeting']:.1f}, at the budget {row['final']:.1f} at "
                  f"{row['final_steps']} steps / {row['final_seconds']:.0f} s, 2 min {row['at_2min']:.1f}, "
                  f"{row['steps_per_s']:.0f} steps/s", flush=True)
            # Rewrite the tables after every run, so an interrupted benchmark keeps its results.
            pq.write_table(_arrow_table(runs), args.out / "learning_runs.parquet")
            pq.write_table(_arrow_table(curves), args.out / "learning_curves.parquet")
    runs.sort(key=run_order)
    algos = algos_present(runs, ALGOS)  # carried runs may hold algorithms outside --algos
    # After the runs, so that it never competes with them for a core (~10 s a letter).
    rows = table_rows(runs, algos, lookahead_scores(args.motion_dir, [r["letter"] for r in runs], controller_env(args)))
    pq.write_table(_arrow_table(rows), args.out / "learning_table.parquet")
    print(f"\n{args.preset} preset, self-collision {args.self_collision}, {len(args.seeds)} seed(s) {args.seeds}, {args.minutes:g} min per run, "
          f"{args.jobs} run(s) at a time; total {time.perf_counter() - t0:.0f} s\n")
    print_table(rows, algos, args.minutes)


def lookahead_scores(motion_dir: Path, letters: list[str], env_config: EnvConfig | None = None) -> dict[str, float]:
    """The one-step lookahead controller's score per letter (sila_core.evaluation.LookaheadController):
    a reference for how much of retargeting's gap a reactive correction with a perfect one-step
    model removes. Letters whose motion file is missing are left out."""
    paths = {L: motion_file(motion_dir, L) for L in dict.fromkeys(letters)}
    return {L: evaluate_lookahead(load_motion(p), env_config=env_config).total for L, p in paths.items() if p.is_file()}


def algos_present(runs: list[dict], algos: list[str] | tuple[str, ...]) -> list[str]:
    """Those of `algos` that some run used, in that order: the table's algorithm columns."""
    return [a for a in algos if any(r["algo"] == a for r in runs)]


def run_order(run: dict) -> tuple:
    """Table order: letter (A-F, as the paper lists them), then algorithm, then seed."""
    return (run["letter"], ALGOS.index(run["algo"]), run["seed"])


def stored_runs(args: argparse.Namespace, jobs: list[tuple[str, str, int]]) -> tuple[list[dict], list[dict]]:
    """Runs (and their curves) already in --out that this invocation would repeat exactly, plus
    the runs outside its selection, carried through unchanged so that the tables keep them."""
    if not (args.out / "learning_runs.parquet").is_file():
        return [], []
    wanted = {(algo, seed): config_sha(run_config(algo, seed, args)) for _, algo, seed in jobs}
    kept, carried = [], 0
    for r in pq.read_table(args.out / "learning_runs.parquet").to_pylist():
        key = (r["letter"], r["algo"], r["seed"])
        if key not in jobs:
            kept.append(r)
            carried += 1
        elif r.get("minutes") == args.minutes and (r.get("config_sha") == wanted[key[1:]]
                                                    or stored_config_sha(args, *key) == wanted[key[1:]]):
            kept.append(r)
        else:
            print(f"--resume: not reusing {key} (another config or budget)", flush=True)
    keys = {(r["letter"], r["algo"], r["seed"]) for r in kept}
    curves = [c for c in pq.read_table(args.out / "learning_curves.parquet").to_pylist()
              if (c["letter"], c["algo"], c["seed"]) in keys]
    print(f"--resume: reusing {len(kept) - carried} run(s) from {args.out}, keeping {carried} outside this "
          "selection as they are", flush=True)
    return kept, curves


def stored_config_sha(args: argparse.Namespace, letter: str, algo: str, seed: int) -> str | None:
    """The sha of a stored run's config.json as this code resolves it (None if unreadable).

    A row's own config_sha hashes every field the code had then, so a field added later with a
    default would make every older run of an unchanged preset look different."""
    path = run_folder(args, letter, algo, seed) / "config.json"
    try:
        return config_sha(TrainConfig.from_dict(json.loads(path.read_text())))
    except (OSError, ValueError, SiLaError):
        return None


def retabulate(args: argparse.Namespace) -> None:
    for name in ("learning_runs.parquet", "learning_curves.parquet"):
        if not (args.out / name).is_file():
            print(f"learning.py --retabulate: {args.out / name} not found, expected a benchmark's --out folder",
                  file=sys.stderr)
            raise SystemExit(2)
    old = pq.read_table(args.out / "learning_runs.parquet").to_pylist()
    rows = pq.read_table(args.out / "learning_curves.parquet").to_pylist()
    runs = []
    for r in old:
        pts = [CurvePoint(c["steps"], c["wall_seconds"], c["reward"], {}) for c in rows
               if (c["letter"], c["algo"], c["seed"]) == (r["letter"], r["algo"], r["seed"])]
        row, _ = summarise(r["letter"], r["algo"], r["seed"], pts, r["retargeting"], 60.0 * args.minutes)
        row["steps_per_s"] = r["steps_per_s"]  # needs the eval seconds, which only the run row kept
        row.update({k: r[k] for k in ("minutes", "config_sha", "git_commit") if k in r})
        runs.append(row)
    algos = algos_present(runs, args.algos)
    table = table_rows(runs, algos, lookahead_scores(args.motion_dir, [r["letter"] for r in runs], controller_env(args)))
    pq.write_table(_arrow_table(runs), args.out / "learning_runs.parquet")
    pq.write_table(_arrow_table(table), args.out / "learning_table.parquet")
    print_table(table, algos, args.minutes)  # pass the --minutes the runs had


if __name__ == "__main__":
    main()
