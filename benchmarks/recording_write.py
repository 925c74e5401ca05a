"""Size and write time of a Rerun recording of one 2000-step evaluation, against the evaluation's own time.

    .venv/bin/python benchmarks/recording_write.py [--steps 2000] [--repeats 3] [--out DIR]

Prints the evaluation time (the baseline), the best and median write time over the repeats
(the first write in the process, which also pays one-off lazy imports inside rerun, is reported
separately), the file size, and the write/evaluation ratio. The motion is the shipped letter A,
loaded from Parquet as `sila-orchestrate evaluate` does (that load already imports pandas, which
pyarrow otherwise imports on the first numpy conversion and would be charged to the first write).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from orchestrator.recordings import evaluation_metadata, write_evaluation_recording
from sila_core.env import EnvConfig
from sila_core.evaluation import evaluate_retargeting
from sila_core.motion import load_motion, shipped_motion_path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=None, help="folder for the .rrd (default: a temporary one)")
    args = parser.parse_args()

    config = EnvConfig()
    t0 = time.perf_counter()
    result = evaluate_retargeting(load_motion(shipped_motion_path("A")), steps=args.steps, env_config=config)
    eval_s = time.perf_counter() - t0
    meta = evaluation_metadata(result, algorithm="retargeting", seed=0, env_config=config)

    with tempfile.TemporaryDirectory() as tmp:
        folder = args.out or Path(tmp)
        path = folder / f"benchmark_{args.steps}.rrd"
        times = []
        for _ in range(args.repeats + 1):
            t0 = time.perf_counter()
            write_evaluation_recording(result, path, meta)
            times.append(time.perf_counter() - t0)
        size = path.stat().st_size
    first, rest = times[0], times[1:] or times
    best, median = min(rest), statistics.median(rest)
    print(f"evaluation ({args.steps} steps, retargeting on A): {eval_s:.3f} s")
    print(f"recording write: first {first:.3f} s, then best {best:.3f} s, median {median:.3f} s over {len(rest)}")
    print(f"recording size: {size} bytes ({size / 1e6:.2f} MB, {size / args.steps:.0f} bytes/step)")
    print(f"write / evaluation: {median / eval_s:.2f}")


if __name__ == "__main__":
    main()
