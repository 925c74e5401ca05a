"""`report`: Markdown and PNG figures next to a sweep's tables, in the paper's terms.

- pd_tuning: each sub-sweep's best (kp, kd), the Pearson correlation (PCC) of each gain with the
  error, and an error-vs-(kp, kd) scatter. PCC is given on eps_control itself (the paper's) and on
  log10(eps_control), because the error spans orders of magnitude and a few huge values dominate
  a plain PCC.
- hyperparameter: best and worst trials with their parameters, each parameter's PCC with the reward,
  learning curves.
- grid: Table II (retargeting, PPO mean +- std, SAC mean +- std per letter, the paper's beside each)
  and per-step reward curves over seeds per letter and algorithm.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.results import CURVES_FILE, CURVES_SCHEMA, TRIALS_FILE, TRIALS_SCHEMA, read_table
from orchestrator.safe_yaml import load_file
from orchestrator.spec import HP_PARAMS
from sila_core.errors import ConfigError

REPORT_FILE = "report.md"
PAPER_PD = {"kp": 0.22, "kd": 0.87, "pcc_kp": 0.51, "pcc_kd": -0.49}  # Tavella et al., [0, 1] sweep
# Tavella et al., Table II (the authors' motions, 10 seeds): retargeting, (mean, std) of PPO and SAC.
PAPER_TABLE_II: dict[str, dict[str, Any]] = {
    "A": {"retargeting": 1905, "ppo": (1700, 106), "sac": (1661, 62)},
    "B": {"retargeting": 1941, "ppo": (1920, 35), "sac": (1878, 186)},
    "C": {"retargeting": 1899, "ppo": (1833, 37), "sac": (1873, 34)},
    "D": {"retargeting": 1876, "ppo": (1828, 32), "sac": (1887, 19)},
    "E": {"retargeting": 1915, "ppo": (1705, 87), "sac": (1803, 98)},
    "F": {"retargeting": 1915, "ppo": (1893, 38), "sac": (1929, 57)},
}


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) < 3 or np.std(x) == 0 or np.std(y) == 0:
        return math.nan
    return float(np.corrcoef(x, y)[0, 1])


def _fmt(v: Any, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "--"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _md_table(header: list[str], rows: list[list[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def load_sweep(folder: Path) -> tuple[dict[str, Any], list[dict[str, Any]], list[dict[str, Any]]]:
    folder = Path(folder)
    if not (folder / TRIALS_FILE).exists():
        raise ConfigError(f"{folder}: no {TRIALS_FILE}, expected a sweep folder (artifacts/<sweep>)")
    trials = read_table(folder / TRIALS_FILE, TRIALS_SCHEMA).to_pylist()
    curves = read_table(folder / CURVES_FILE, CURVES_SCHEMA).to_pylist()
    if not (folder / "spec.yaml").exists():  # report.md and the figures go only where a sweep wrote its spec
        raise ConfigError(f"{folder}: no spec.yaml, expected a sweep folder written by `sila-orchestrate sweep`")
    spec: Any = load_file(folder / "spec.yaml")
    if not isinstance(spec, dict):
        raise ConfigError(f"{folder / 'spec.yaml'}: {type(spec).__name__}, expected the spec mapping the sweep wrote")
    return spec, trials, curves


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # files only; no display on CI or a cluster head node
    import matplotlib.pyplot as plt

    return plt


def _status_line(trials: list[dict[str, Any]]) -> str:
    counts = {s: sum(1 for t in trials if t["status"] == s) for s in ("complete", "failed", "pruned")}
    return f"{len(trials)} trials: {counts['complete']} complete, {counts['failed']} failed, {counts['pruned']} pruned."


def _failures(trials: list[dict[str, Any]]) -> str:
    failed = [t for t in trials if t["status"] == "failed"]
    if not failed:
        return ""
    rows = [[t["trial_id"], (t["error"] or "")[:120]] for t in failed[:20]]
    return "\n\n### Failed trials\n\n" + _md_table(["trial", "error"], rows)


# ---- pd_tuning -------------------------------------------------------------------------------
def pd_section(folder: Path, trials: list[dict[str, Any]]) -> str:
    done = [t for t in trials if t["status"] == "complete" and t["objective"] is not None]
    studies = sorted({t["study"] for t in trials}, key=lambda s: -max(t["gain_bound"] or 0 for t in trials if t["study"] == s))
    rows, panels = [], []
    for study in studies:
        ts = [t for t in done if t["study"] == study]
        if not ts:
            rows.append([study, 0, None, None, None, None, None, None, None])
            continue
        kp = np.array([t["kp"] for t in ts])
        kd = np.array([t["kd"] for t in ts])
        err = np.array([t["objective"] for t in ts])
        best = min(ts, key=lambda t: t["objective"])
        log_err = np.log10(np.maximum(err, 1e-12))
        rows.append([study, len(ts), best["kp"], best["kd"], best["objective"], pearson(kp, err), pearson(kd, err),
                     pearson(kp, log_err), pearson(kd, log_err)])
        panels.append((study, kp, kd, log_err, best))
    text = [
        "## PD controller tuning",
        "",
        "Objective: eps_control = eps_pose + eps_vel (means over the episode's steps; minimised), retargeting "
        "under gains (kp, kd) on a seeded random motion. PCC: Pearson correlation of each gain with the error, "
        "on eps_control and on log10(eps_control).",
        "",
        _md_table(["sub-sweep", "trials", "best kp", "best kd", "best eps_control", "PCC kp", "PCC kd",
                   "PCC kp (log)", "PCC kd (log)"], rows),
        "",
        f"Paper ([0, 1] sweep): best kp {PAPER_PD['kp']}, kd {PAPER_PD['kd']}; PCC kp {PAPER_PD['pcc_kp']:+.2f}, "
        f"kd {PAPER_PD['pcc_kd']:+.2f}.",
    ]
    if panels:
        plt = _plt()
        fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), squeeze=False)
        for ax, (study, kp, kd, log_err, best) in zip(axes[0], panels, strict=True):
            sc = ax.scatter(kp, kd, c=log_err, cmap="viridis_r", s=18)
            ax.scatter([best["kp"]], [best["kd"]], marker="*", s=160, c="red", label="best")
            ax.set_title(study)
            ax.set_xlabel("kp")
            ax.set_ylabel("kd")
            fig.colorbar(sc, ax=ax, label="log10 eps_control")
            ax.legend(loc="upper right", fontsize=8)
        fig.tight_layout()
        fig.savefig(folder / "pd_error_scatter.png", dpi=110)
        plt.close(fig)
        text += ["", "![error vs gains](pd_error_scatter.png)"]
    return "\n".join(text)


# ---- hyperparameter --------------------------------------------------------------------------
def _mean_std_by_step(pts: list[tuple[int, float]]) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(steps, rewards) points of several runs -> per-step mean and std, and the most runs at a step."""
    steps = np.array(sorted({p[0] for p in pts}))
    vals = [[r for s, r in pts if s == st] for st in steps]
    mean = np.array([np.mean(v) for v in vals])
    std = np.array([np.std(v) for v in vals])
    return steps, mean, std, max(len(v) for v in vals)


def _curves_figure(path: Path, curves: list[dict[str, Any]], groups: dict[str, list[str]], title: str) -> None:
    """One panel per group; each group's trials (or seeds) as mean +- std over evaluations."""
    plt = _plt()
    n = max(1, len(groups))
    cols = min(3, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 3.2 * rows), squeeze=False)
    for ax, (name, series) in zip(axes.ravel(), groups.items(), strict=False):
        for label in series:
            pts = sorted((c["env_steps"], c["reward"]) for c in curves if c["_group"] == label)
            if not pts:
                continue
            steps, mean, std, runs = _mean_std_by_step(pts)
            ax.plot(steps, mean, label=label)
            if runs > 1:
                ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
        ax.set_title(name)
        ax.set_xlabel("env steps")
        ax.set_ylabel("reward")
        if len(series) <= 8:
            ax.legend(fontsize=7)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def hyperparameter_section(folder: Path, spec: dict[str, Any], trials: list[dict[str, Any]],
                           curves: list[dict[str, Any]]) -> str:
    space = list((spec.get("hyperparameter") or {}).get("space", {})) or [
        p for p in HP_PARAMS if any(t[p] is not None for t in trials)
    ]
    done = sorted([t for t in trials if t["status"] == "complete" and t["objective"] is not None],
                  key=lambda t: -t["objective"])
    header = ["trial", "reward", "+- seeds", "status", *space]
    train = (spec.get("hyperparameter") or {}).get("train") or {}
    steps = (train.get("overrides") or {}).get("eval_steps", 2000)
    text = ["## Hyperparameter search", "", f"Objective: the final {steps}-step cumulative reward (maximised), mean "
            "over the trial's seeds.", ""]
    if done:
        k = min(5, len(done))
        text += ["### Best trials", "", _md_table(header, [[t["trial_id"], t["objective"], t["reward_std"], t["status"],
                                                            *[t[p] for p in space]] for t in done[:k]])]
        text += ["", "### Worst trials", "", _md_table(header, [[t["trial_id"], t["objective"], t["reward_std"],
                                                                 t["status"], *[t[p] for p in space]]
                                                                for t in done[::-1][:k]])]
        reward = np.array([t["objective"] for t in done])
        pcc_rows = []
        for p in space:
            vals = np.array([t[p] if t[p] is not None else np.nan for t in done], dtype=float)
            log_pcc = pearson(np.log10(vals), reward) if np.all(vals[np.isfinite(vals)] > 0) else math.nan
            pcc_rows.append([p, pearson(vals, reward), log_pcc])
        text += ["", "### Parameter correlation with the reward", "",
                 _md_table(["parameter", "PCC", "PCC (log10 parameter)"], pcc_rows)]
    if curves:
        for c in curves:
            c["_group"] = c["trial_id"]
        ids = sorted({c["trial_id"] for c in curves})
        _curves_figure(folder / "hp_curves.png", curves, {"all trials": ids}, "learning curves")
        text += ["", "![learning curves](hp_curves.png)"]
    return "\n".join(text)


# ---- grid ------------------------------------------------------------------------------------
def grid_section(folder: Path, spec: dict[str, Any], trials: list[dict[str, Any]], curves: list[dict[str, Any]]) -> str:
    done = [t for t in trials if t["status"] == "complete" and t["objective"] is not None]
    letters = sorted({t["letter"] for t in trials if t["letter"]})
    algos = [a for a in ("ppo", "sac") if any(t["algo"] == a for t in trials)]
    # Each run's best evaluation (the best_model.zip that training keeps): a policy's score
    # swings between evaluations, so the medians table gives it beside the final score.
    best: dict[str, float] = {}
    for c in curves:
        best[c["trial_id"]] = max(best.get(c["trial_id"], -math.inf), float(c["reward"]))
    rows, median_rows = [], []
    retargeting: dict[str, float] = {}
    for letter in letters:
        paper = PAPER_TABLE_II.get(letter, {})
        row: list[Any] = [letter]
        median_row: list[Any] = [letter]
        rt = [t["objective"] for t in done if t["letter"] == letter and t["algo"] == "retargeting"]
        row += [rt[0] if rt else None, paper.get("retargeting", "--")]
        if rt:
            retargeting[letter] = rt[0]
        for algo in algos:
            runs = [t for t in done if t["letter"] == letter and t["algo"] == algo]
            vals = [t["objective"] for t in runs]
            bests = [best[t["trial_id"]] for t in runs if t["trial_id"] in best]
            row.append(f"{np.mean(vals):.1f} ± {np.std(vals):.1f} (n={len(vals)})" if vals else "--")
            row.append(f"{paper[algo][0]} ± {paper[algo][1]}" if algo in paper else "--")
            median_row.append(f"{np.median(vals):.1f}" if vals else "--")
            median_row.append(f"{np.median(bests):.1f}" if bests else "--")
            median_row.append(paper[algo][0] if algo in paper else "--")
        rows.append(row)
        median_rows.append(median_row)
    steps = (spec.get("grid") or {}).get("eval_steps", 2000)
    header, median_header = ["letter", "retargeting", "paper"], ["letter"]
    for algo in algos:
        header += [f"{algo.upper()} mean ± std", "paper"]
        median_header += [f"{algo.upper()} median final", f"{algo.upper()} median best evaluation", "paper mean"]
    text = [f"## Table II: {steps}-step cumulative reward per letter", "",
            "Each `paper` column is Tavella et al.'s Table II (the authors' motions A-F, 10 seeds) beside "
            "the column before it.", "", _md_table(header, rows)]
    text += ["", "### Medians over seeds", "", _md_table(median_header, median_rows)]
    if curves:
        _grid_curves(folder / "grid_curves.png", curves, letters, algos, steps, retargeting)
        text += ["", "![per-step reward over seeds](grid_curves.png)"]
    return "\n".join(text)


def _grid_curves(path: Path, curves: list[dict[str, Any]], letters: list[str], algos: list[str], eval_steps: int,
                 retargeting: dict[str, float]) -> None:
    """Per-step reward (the evaluation's total / its steps) against env steps, one panel a letter,
    as in the paper's learning-curve figure; retargeting as a dashed line."""
    plt = _plt()
    cols = min(3, len(letters))
    rows = math.ceil(len(letters) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 3.2 * rows), squeeze=False)
    for ax, letter in zip(axes.ravel(), letters, strict=False):
        for algo in algos:
            pts = [(c["env_steps"], c["reward"] / eval_steps) for c in curves if c["letter"] == letter and c["algo"] == algo]
            if not pts:
                continue
            steps, mean, std, _ = _mean_std_by_step(pts)
            ax.plot(steps, mean, label=f"{algo} (mean over seeds)")
            ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
        if letter in retargeting:
            ax.axhline(retargeting[letter] / eval_steps, color="k", linestyle="--", linewidth=0.8, label="retargeting")
        ax.set_title(f"letter {letter}")
        ax.set_xlabel("env steps")
        ax.set_ylabel("per-step reward")
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(letters):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_report(folder: Path) -> Path:
    """Write report.md and its figures; on any error nothing is left in `folder` (they are made in a
    hidden staging folder and moved in only once all of them exist)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{folder}: is a file, expected a sweep folder (artifacts/<sweep>)")
    spec, trials, curves = load_sweep(folder)
    try:
        stage = Path(tempfile.mkdtemp(prefix=".report.", dir=folder))
    except OSError as exc:
        raise ConfigError(f"{folder}: cannot write the report there ({exc.strerror or type(exc).__name__}), "
                          "expected a writable sweep folder") from None
    try:
        _write_report(stage, folder, spec, trials, curves)
        for made in sorted(stage.iterdir()):
            os.replace(made, folder / made.name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return folder / REPORT_FILE


def _write_report(folder: Path, sweep_dir: Path, spec: dict[str, Any], trials: list[dict[str, Any]],
                  curves: list[dict[str, Any]]) -> Path:
    kind = spec.get("kind") or (trials[0]["kind"] if trials else "")
    name = spec.get("name") or sweep_dir.name
    parts = [f"# Sweep report: {name}", "", f"Kind: {kind}. {_status_line(trials)}"]
    if spec.get("description"):
        parts += ["", str(spec["description"])]
    parts.append("")
    if kind == "pd_tuning":
        parts.append(pd_section(folder, trials))
    elif kind == "hyperparameter":
        parts.append(hyperparameter_section(folder, spec, trials, curves))
    elif kind == "grid":
        parts.append(grid_section(folder, spec, trials, curves))
    parts.append(_failures(trials))
    out = folder / REPORT_FILE
    out.write_text("\n".join(parts).rstrip() + "\n")
    return out


