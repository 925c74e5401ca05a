"""SAC training speed: SB3's defaults at the paper's 1024/512 MLP against the `fast` preset.

Env steps/s of `model.learn` after the warm-up (learning_starts), both measured in this one
process back to back, so machine load affects them alike (rounds alternate; best round counts).
`--gradient-steps 2 1` adds the fast preset with fewer updates per 64 transitions (the actor
delay scaled to the same env steps), and the env's own rate to divide by.

    python benchmarks/sac_speed.py [--seconds 60] [--rounds 2] [--gradient-steps 2 1]
"""

from __future__ import annotations

import argparse

from training_throughput import env_rate, train_rate  # this folder is on sys.path when the script runs

from sila_core.learning import TrainConfig


def variants(gradient_steps: list[int]) -> dict[str, TrainConfig]:
    # The baseline: SB3's SAC defaults with the paper's network on the paper's inputs.
    defaults = TrainConfig.from_preset("sac", "paper", algo_params={
        "train_freq": 1, "gradient_steps": 1, "learning_starts": 1000})  # SB3's one update per transition
    fast = TrainConfig.from_preset("sac", "fast")
    p = fast.algo_params
    actor = "per-joint " + "/".join(map(str, fast.per_joint_actor)) if fast.per_joint_actor else "MLP"
    label = (f"fast preset ({actor} actor, {'/'.join(map(str, fast.hidden_sizes))} critics, {fast.policy_features} inputs, "
             f"train_freq {p['train_freq']}, gradient_steps {p['gradient_steps']}), {fast.n_envs} envs")
    out = {f"SB3 defaults, 1024/512, paper inputs, {defaults.n_envs} envs": defaults, label: fast}
    for g in gradient_steps:
        delay = -(-int(p["actor_delay_updates"]) * g // int(p["gradient_steps"]))  # rounded up
        out[f"fast preset, gradient_steps {g} (actor delay {delay})"] = TrainConfig.from_preset(
            "sac", "fast", algo_params={"gradient_steps": g, "actor_delay_updates": delay})
    return out


def measure(config: TrainConfig, seconds: float) -> float:
    return train_rate(config, config.env_workers, seconds)  # as train() runs it (fast SAC: 1 env worker)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--gradient-steps", type=int, nargs="*", default=[])
    args = ap.parse_args()
    best: dict[str, float] = {}
    env_name = "env alone (fast SAC's env)"
    for _ in range(args.rounds):
        best[env_name] = max(best.get(env_name, 0.0), env_rate(TrainConfig.from_preset("sac", "fast"), 10.0))
        for name, cfg in variants(args.gradient_steps).items():
            best[name] = max(best.get(name, 0.0), measure(cfg, args.seconds))
            print(f"{name}: {best[name]:.0f} env steps/s", flush=True)
    print()
    env = best[env_name]
    print("| variant | env steps/s | of the env's rate |\n|---|---|---|")
    for name, sps in best.items():
        print(f"| {name} | {sps:.0f} | {sps / env:.2f} |")


if __name__ == "__main__":
    main()
