"""Training throughput against the env's own rate, measured in this one run.

For PPO and SAC `fast` (TrainConfig.from_preset(algo, "fast"), letter A; `fast` PPO collects its
rollouts in a worker process beside the learner, TrainConfig.async_rollouts: two processes, or two
+ --workers env workers), `ppo-sync`, `fast` PPO with SB3's own loop in one process (+ --workers),
and `ppo-tanh-64`, that loop with `fast` PPO's earlier learner (64/64 + 256/256 tanh,
benchmarks/ppo_learner_size.py); `fast` SAC runs its compiled gradient steps while one env worker
steps the envs (TrainConfig.overlap_updates; two processes), `sac-sync` runs them between
collections in one process, `sac-sb3` is SB3's own SAC step and loop, and `sac-64x64` the preset
before (64/64 + 128/128, compiled, one process); prints env steps/s of:
  env        one training env (the factory's wrappers included) stepped alone with zero actions
  vec        the training vec env (all n_envs, VecNormalize included) with zero actions: no learner
  train      model.learn after the warm-up (one PPO rollout, SAC's learning_starts)
and train/env, for the envs in this process (workers 0) and in worker processes (--workers).
The learner's arithmetic alone is timed too (`learner`: the policy's forward at the rollout's
batch and the update's forward, backward and optimiser steps at the preset's minibatch sizes,
per env step, with none of SB3's bookkeeping): env / (env + learner) is the best train/env any
synchronous training loop around these networks and update counts reaches on this host. For
`ppo` the learner runs beside the rollout, and the bound is the rollout worker's own:
env / (env + actor), `actor` being the worker's numpy policy sampling per env step.
Rounds alternate between the variants and the best round of each counts, so machine load
affects them alike; the bare PyBullet rate of the same run is printed first (env_throughput).

--sac-networks ACTOR/CRITICS ... times SAC `fast`'s learner arithmetic with other network sizes as well
(e.g. 32x32/64x64: a per-joint actor 32/32 and critics 64/64; mlp/128x128: no per-joint actor), the
preset's update counts kept, and the best train/env each allows against SAC's env rate.

    python benchmarks/training_throughput.py [--seconds 20] [--rounds 2] [--algos ppo ppo-sync sac ppo-tanh-64]
        [--workers 0 1 2] [--sac-networks 64x64/128x128 16x16/64x64 ...]
"""

from __future__ import annotations

import argparse
import os
import time
import timeit
from dataclasses import replace
from typing import Any

import numpy as np

from sila_core.learning import TrainConfig
from sila_core.learning.algorithms import EnvFactory, build_model, local_vec_env, make_vec_env
from sila_core.model.hands import DEFAULT_HAND_MODEL, HAND_MODELS
from sila_core.motion import ReferenceMotion, load_motion, random_motion, shipped_motion_path

MOTION = "A"
HAND = DEFAULT_HAND_MODEL  # --hand-model


def _motion() -> ReferenceMotion:
    """SiLa's letter A on the paper's hand; a smooth random motion on another."""
    return load_motion(shipped_motion_path(MOTION)) if HAND == DEFAULT_HAND_MODEL else random_motion(0, hand=HAND)


def _on_hand(config: TrainConfig) -> TrainConfig:
    return replace(config, env=replace(config.env, sim=replace(config.env.sim, hand_model=HAND)))


def variant_config(name: str) -> TrainConfig:
    return _on_hand(_variant_config(name))


def _variant_config(name: str) -> TrainConfig:
    if name == "ppo-tanh-64":
        from ppo_learner_size import design_overrides  # this folder is on sys.path when the script runs

        return TrainConfig.from_preset("ppo", "fast", **design_overrides("tanh-64 e5"))
    if name == "ppo-sync":
        return TrainConfig.from_preset("ppo", "fast", async_rollouts=False)
    if name == "sac-sync":  # the compiled gradient steps, all between two collections
        return TrainConfig.from_preset("sac", "fast", overlap_updates=False, env_workers=0)
    if name == "sac-sb3":  # SB3's own gradient step and exploration actions
        return TrainConfig.from_preset("sac", "fast", compiled_update=False, overlap_updates=False, env_workers=0)
    if name == "sac-64x64":  # the preset before: per-joint actor 64/64, critics 128/128, compiled, one process
        return TrainConfig.from_preset("sac", "fast", per_joint_actor=(64, 64), hidden_sizes=(128, 128),
                                       overlap_updates=False, env_workers=0)
    return TrainConfig.from_preset(name, "fast")


def bare_rate(steps: int = 3000) -> float:
    from env_throughput import bare_loop  # this folder is on sys.path when the script runs

    from sila_core.env import EnvConfig, ImitationEnv
    from sila_core.sim import SimConfig

    env = ImitationEnv(_motion(), EnvConfig(sim=SimConfig(hand_model=HAND)))
    env.reset(seed=0)
    try:
        return max(bare_loop(env, steps) for _ in range(3))
    finally:
        env.close()


def env_rate(config: TrainConfig, seconds: float) -> float:
    env_config = config.env if config.train_reward is None else replace(config.env, reward=config.train_reward)
    env = EnvFactory(_motion(), env_config, config.policy_features,
                     config.reward_offset, config.train_velocity_window)()
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    env.reset(seed=0)
    done, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(500):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        done += 500
    env.close()
    return done / (time.perf_counter() - t0)


def vec_rate(config: TrainConfig, workers: int, seconds: float) -> float:
    venv = local_vec_env(config, _motion(), workers)  # async: the worker's envs
    try:
        venv.reset()
        actions = np.zeros((config.n_envs, *venv.action_space.shape), dtype=np.float32)
        done, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            for _ in range(100):
                venv.step(actions)
            done += 100 * config.n_envs
        return done / (time.perf_counter() - t0)
    finally:
        venv.close()


def train_rate(config: TrainConfig, workers: int, seconds: float) -> float:
    import torch

    torch.set_num_threads(1)  # as sila_core.learning.train does
    venv = make_vec_env(config, _motion(), workers)
    try:
        model = build_model(config, venv)
        if config.algo == "ppo":
            chunk = int(config.algo_params["n_steps"]) * config.n_envs  # one rollout and its update
            model.learn(chunk)
        else:
            chunk = 512
            model.learn(int(config.algo_params["learning_starts"]) + chunk)
        done, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            model.learn(chunk, reset_num_timesteps=False)
            done += chunk
        return done / (time.perf_counter() - t0)
    finally:
        venv.close()


def _timed(fn: Any, seconds: float) -> float:
    """Seconds per call of fn: the best of 3 batches of calls, each batch about `seconds` / 6 long."""
    timer = timeit.Timer(fn)
    n, t = timer.autorange()  # also the warm-up call(s)
    n = max(n, int(n * seconds / 6 / t))
    return min(timer.repeat(3, n)) / n


def learner_us(config: TrainConfig, seconds: float) -> float:
    """Microseconds of learner arithmetic per env step for `config`'s networks and update counts."""
    import torch
    import torch.nn.functional as F

    torch.set_num_threads(1)
    venv = local_vec_env(config, _motion(), 0)
    try:
        model = build_model(config, venv)
    finally:
        venv.close()
    p, policy = config.algo_params, model.policy
    obs_dim, act_dim, n_envs = venv.observation_space.shape[0], venv.action_space.shape[0], config.n_envs
    gen = torch.Generator().manual_seed(0)
    rollout_obs = torch.randn(n_envs, obs_dim, generator=gen)
    batch = int(p["batch_size"])
    obs, act = torch.randn(batch, obs_dim, generator=gen), torch.randn(batch, act_dim, generator=gen).clamp(-1, 1)
    if config.async_rollouts:  # the rollout worker's policy sampling, per env step
        from sila_core.learning.rollout_policy import NumpyActor

        actor, obs_np = NumpyActor(policy, 0), rollout_obs.numpy()
        return 1e6 * _timed(lambda: actor.sample(obs_np), seconds) / n_envs
    if config.algo == "ppo":
        def act_step() -> None:
            with torch.no_grad():
                policy(rollout_obs)

        adv, ret, old_logp = torch.randn(batch, generator=gen), torch.randn(batch, generator=gen), torch.zeros(batch)

        def update() -> None:  # PPO.train's arithmetic for one minibatch
            values, log_prob, entropy = policy.evaluate_actions(obs, act)
            ratio = torch.exp(log_prob - old_logp)
            a = (adv - adv.mean()) / (adv.std() + 1e-8)
            pg = -torch.min(a * ratio, a * torch.clamp(ratio, 0.8, 1.2)).mean()
            loss = pg + 0.5 * F.mse_loss(ret, values.flatten()) - 0.0 * entropy.mean()
            policy.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 0.5)
            policy.optimizer.step()

        rollout = int(p["n_steps"]) * n_envs
        updates = int(p["n_epochs"]) * (rollout // batch)
        return 1e6 * (int(p["n_steps"]) * _timed(act_step, seconds) + updates * _timed(update, seconds)) / rollout

    per_step = int(p["gradient_steps"]) / (int(p["train_freq"]) * n_envs)  # gradient steps per env step
    if config.compiled_update:  # SACUpdate's gradient steps (replay sampling included) and actions
        from sila_core.learning.sac_update import SACUpdate

        rng = np.random.default_rng(0)
        for _ in range(max(batch // n_envs, 1) * 4):
            o = rng.normal(size=(2, n_envs, obs_dim)).astype(np.float32)
            model.replay_buffer.add(o[0], o[1], rng.uniform(-1, 1, (n_envs, act_dim)).astype(np.float32),
                                    rng.normal(size=n_envs).astype(np.float32), np.zeros(n_envs), [{}] * n_envs)
        update, g, obs_np = SACUpdate(model), int(p["gradient_steps"]), rollout_obs.numpy()
        return 1e6 * (_timed(lambda: update.act(obs_np), seconds) / n_envs
                      + per_step * _timed(lambda: update.train(g, batch), seconds) / g)

    from stable_baselines3.common.utils import polyak_update

    actor, critic, target = model.actor, model.critic, model.critic_target
    rew, done = torch.randn(batch, 1, generator=gen), torch.zeros(batch, 1)

    def act_step() -> None:
        with torch.no_grad():
            actor(rollout_obs, deterministic=False)

    def update() -> None:  # SAC.train's arithmetic for one gradient step (fixed ent_coef)
        actions_pi, log_prob = actor.action_log_prob(obs)
        with torch.no_grad():
            next_a, next_logp = actor.action_log_prob(obs)
            next_q = torch.min(torch.cat(target(obs, next_a), dim=1), dim=1, keepdim=True)[0] - 0.01 * next_logp.reshape(-1, 1)
            target_q = rew + (1 - done) * 0.95 * next_q
        critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in critic(obs, act))
        critic.optimizer.zero_grad()
        critic_loss.backward()
        critic.optimizer.step()
        min_q = torch.min(torch.cat(critic(obs, actions_pi), dim=1), dim=1, keepdim=True)[0]
        actor_loss = (0.01 * log_prob.reshape(-1, 1) - min_q).mean()
        actor.optimizer.zero_grad()
        actor_loss.backward()
        actor.optimizer.step()
        polyak_update(critic.parameters(), target.parameters(), float(p.get("tau", 0.005)))

    return 1e6 * (_timed(act_step, seconds) / n_envs + per_step * _timed(update, seconds))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--algos", nargs="+", default=["ppo", "ppo-sync", "sac", "sac-sync", "sac-sb3"], choices=["ppo", "ppo-sync", "sac", "sac-sync", "sac-sb3", "sac-64x64", "ppo-tanh-64"])
    ap.add_argument("--workers", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--sac-networks", nargs="*", default=[], metavar="ACTOR/CRITICS")
    ap.add_argument("--hand-model", choices=HAND_MODELS, default=DEFAULT_HAND_MODEL,
                    help="the hand (default paper15; another hand trains on a random motion of its own)")
    args = ap.parse_args()
    global HAND
    HAND = args.hand_model
    print(f"hand model {HAND}")
    try:  # a malformed one fails before any timing
        networks = {spec: sac_network(spec) for spec in args.sac_networks}
    except ValueError as e:
        ap.error(str(e))
    print(f"host: {os.cpu_count()} CPUs, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"bare PyBullet (env_throughput's bare loop): {bare_rate():.0f} steps/s", flush=True)
    best: dict[tuple[str, str, int], float] = {}
    for _ in range(args.rounds):
        for algo in args.algos:
            config = variant_config(algo)
            key = (algo, "env", 0)
            best[key] = max(best.get(key, 0.0), env_rate(config, args.seconds / 4))
            for workers in args.workers:
                for kind, fn in (("vec", vec_rate), ("train", train_rate)):
                    seconds = args.seconds / 4 if kind == "vec" else args.seconds
                    key = (algo, kind, workers)
                    best[key] = max(best.get(key, 0.0), fn(config, workers, seconds))
                    print(f"  {algo} {kind} workers={workers}: {best[key]:.0f} env steps/s", flush=True)
            key = (algo, "learner", 0)
            best[key] = min(best.get(key, float("inf")), learner_us(config, args.seconds / 2))
            what = "rollout worker's policy" if config.async_rollouts else "learner arithmetic"
            print(f"  {algo} {what}: {best[key]:.0f} us per env step", flush=True)
    print(f"\n{'algo':>11} {'workers':>7} {'env/s':>7} {'vec/s':>7} {'train/s':>8} {'train/env':>10} {'vs workers=1':>13}")
    for algo in args.algos:
        env = best[(algo, "env", 0)]
        for workers in args.workers:
            vec, train = best[(algo, "vec", workers)], best[(algo, "train", workers)]
            one = best.get((algo, "train", 1))
            rel = f"{train / one:.2f}x train, {vec / best[(algo, 'vec', 1)]:.2f}x vec" if one and workers > 1 else ""
            print(f"{algo:>11} {workers:>7} {env:>7.0f} {vec:>7.0f} {train:>8.0f} {train / env:>10.2f} {rel:>13}")
    print(f"\n{'algo':>11} {'env us':>7} {'learner us':>11} {'best train/env':>15} {'train/env (workers 0)':>22}"
          "   (ppo: 'learner' is the rollout worker's policy)")
    for algo in args.algos:
        env_us, learner = 1e6 / best[(algo, "env", 0)], best[(algo, "learner", 0)]
        print(f"{algo:>11} {env_us:>7.0f} {learner:>11.0f} {env_us / (env_us + learner):>15.2f} "
              f"{best[(algo, 'train', 0)] / best[(algo, 'env', 0)] if 0 in args.workers else float('nan'):>22.2f}")
    if "ppo-sync" in args.algos and "ppo-tanh-64" in args.algos:
        for workers in args.workers:
            print(f"ppo-sync against ppo-tanh-64, workers={workers}: "
                  f"{best[('ppo-sync', 'train', workers)] / best[('ppo-tanh-64', 'train', workers)]:.2f}x train")
    if "ppo" in args.algos and "ppo-sync" in args.algos and 0 in args.workers:
        for workers in args.workers:
            print(f"ppo ({2 + workers} processes: learner, rollout worker, {workers} env workers) against ppo-sync "
                  f"(1 process): {best[('ppo', 'train', workers)] / best[('ppo-sync', 'train', 0)]:.2f}x train")
    if "sac" in args.algos and 1 in args.workers and 0 in args.workers:
        for other in ("sac-sync", "sac-sb3", "sac-64x64"):
            if other in args.algos:
                print(f"sac (the preset: learner + 1 env worker) against {other} (1 process): "
                      f"{best[('sac', 'train', 1)] / best[(other, 'train', 0)]:.2f}x train")
    if networks:
        env = best.get(("sac", "env", 0)) or env_rate(variant_config("sac"), args.seconds / 4)
        env_us = 1e6 / env
        print(f"\nSAC `fast`'s learner arithmetic with other networks, the preset's 8 updates per 64 transitions "
              f"(env {env_us:.0f} us per step):")
        print(f"{'actor/critics':>16} {'learner us':>11} {'best train/env':>15}")
        for spec, overrides in networks.items():
            config = _on_hand(TrainConfig.from_preset("sac", "fast", **overrides))
            us = min(learner_us(config, args.seconds / 2) for _ in range(args.rounds))
            print(f"{spec:>16} {us:>11.0f} {env_us / (env_us + us):>15.2f}")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def sac_network(spec: str) -> dict[str, Any]:
    """TrainConfig overrides for 'AxB/CxD' (per-joint actor A/B, critics C/D; 'mlp' for no per-joint actor)."""
    try:
        actor, critics = spec.split("/")
        sizes = tuple(int(x) for x in critics.split("x"))
        joint = None if actor == "mlp" else tuple(int(x) for x in actor.split("x"))
    except ValueError:
        raise ValueError(f"--sac-networks: {spec!r}, expected ACTOR/CRITICS such as 32x32/64x64 or mlp/128x128") from None
    return {"per_joint_actor": joint, "hidden_sizes": sizes}


if __name__ == "__main__":
    main()
