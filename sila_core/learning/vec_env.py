"""Vectorised training envs: in this process, or in worker processes over shared memory.

Both give the numbers SB3's DummyVecEnv gives for the same envs and seeds (tested); they differ
in what a step costs:
    InProcessVecEnv    DummyVecEnv without its per-step deepcopy of the info dicts and the
                       observation buffer (~10 us per env step here): the envs return fresh
                       dicts and observations every step, so nothing aliases.
    SharedMemoryVecEnv the envs split over worker processes, each stepping its own envs in
                       turn. Actions, observations, rewards and done flags live in shared
                       memory; a step is one small message per worker each way (the info
                       dicts that are not empty, e.g. at an episode's end), where SB3's
                       SubprocVecEnv pickles every env's step through its own pipe.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper

_STEP, _RESET, _CALL, _CLOSE = 0, 1, 2, 3


def _check_finite(actions: np.ndarray) -> None:
    if not np.isfinite(actions).all():
        raise ValueError(f"non-finite actions {actions!r}: the policy diverged")


class InProcessVecEnv(DummyVecEnv):
    """DummyVecEnv for envs that return a new info dict and observation array every step."""

    def step_async(self, actions: np.ndarray) -> None:
        _check_finite(actions)
        self.actions = actions

    def step_wait(self) -> Any:
        envs, actions, rews, dones, infos = self.envs, self.actions, self.buf_rews, self.buf_dones, self.buf_infos
        buf = self.buf_obs[None]
        for i in range(self.num_envs):
            obs, rews[i], terminated, truncated, info = envs[i].step(actions[i])
            done = terminated or truncated
            dones[i] = done
            info["TimeLimit.truncated"] = truncated and not terminated
            if done:
                info["terminal_observation"] = obs
                obs, self.reset_infos[i] = envs[i].reset()
            infos[i] = info
            buf[i] = obs
        return buf.copy(), rews.copy(), dones.copy(), list(infos)

    def _obs_from_buf(self) -> Any:
        return self.buf_obs[None].copy()


def worker_context(start_method: str) -> Any:
    """The multiprocessing context for training workers."""
    ctx = mp.get_context(start_method)
    if start_method == "forkserver":
        # Workers fork from a server that has imported torch, SB3 and the env once (~2 s a worker
        # otherwise); no effect once this process's server is running.
        ctx.set_forkserver_preload(["sila_core.learning.algorithms", "sila_core.learning.async_ppo"])
    return ctx


def _shared(shape: tuple[int, ...], dtype: Any) -> tuple[Any, np.ndarray]:
    raw = mp.RawArray("b", max(1, int(np.prod(shape)) * np.dtype(dtype).itemsize))
    return raw, np.frombuffer(raw, dtype=dtype, count=int(np.prod(shape))).reshape(shape)


def _views(raws: Sequence[Any], n_envs: int, obs_shape: tuple[int, ...], act_shape: tuple[int, ...]) -> list[np.ndarray]:
    shapes = ((n_envs, *act_shape), (n_envs, *obs_shape), (n_envs,), (n_envs, 2))
    dtypes = (np.float64, np.float32, np.float32, np.bool_)
    return [np.frombuffer(r, dtype=d, count=int(np.prod(s))).reshape(s) for r, s, d in zip(raws, shapes, dtypes, strict=True)]


def _worker(conn: Any, fns: CloudpickleWrapper, first: int, n_envs: int, raws: Sequence[Any],
            obs_shape: tuple[int, ...], act_shape: tuple[int, ...]) -> None:
    envs = [fn() for fn in fns.var]
    actions, obs_buf, rews, flags = _views(raws, n_envs, obs_shape, act_shape)
    local = range(first, first + len(envs))
    try:
        while True:
            cmd, arg = conn.recv()
            if cmd == _STEP:
                extra = []  # (env index, info, reset info) where there is something to say
                for i, env in zip(local, envs, strict=True):
                    obs, rews[i], terminated, truncated, info = env.step(actions[i])
                    flags[i, 0], flags[i, 1] = terminated, truncated
                    reset_info = None
                    if terminated or truncated:
                        info["terminal_observation"] = obs
                        obs, reset_info = env.reset()
                    obs_buf[i] = obs
                    if info or reset_info:
                        extra.append((i, info, reset_info))
                conn.send(extra)
            elif cmd == _RESET:
                reset_infos = []
                for i, env in zip(local, envs, strict=True):
                    seed, options = arg[i - first]
                    obs_buf[i], info = env.reset(seed=seed, **({"options": options} if options else {}))
                    reset_infos.append(info)
                conn.send(reset_infos)
            elif cmd == _CALL:
                fn, indices = arg
                conn.send([fn.var(envs[i - first]) for i in indices])
            elif cmd == _CLOSE:
                break
    except KeyboardInterrupt:
        pass
    finally:
        for env in envs:
            env.close()
        conn.close()


class SharedMemoryVecEnv(VecEnv):
    """`env_fns` split into `n_workers` contiguous groups, each stepped by one worker process."""

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], n_workers: int, start_method: str = "forkserver") -> None:
        n_envs = len(env_fns)
        if not 1 <= n_workers <= n_envs:
            raise ValueError(f"n_workers: {n_workers}, expected 1 to {n_envs} (the number of envs)")
        probe = env_fns[0]()
        observation_space, action_space = probe.observation_space, probe.action_space
        probe.close()
        self._obs_shape, self._act_shape = tuple(observation_space.shape), tuple(action_space.shape)
        raws = [_shared(s, d)[0] for s, d in (((n_envs, *self._act_shape), np.float64),
                                               ((n_envs, *self._obs_shape), np.float32), ((n_envs,), np.float32),
                                               ((n_envs, 2), np.bool_))]
        self._actions, self._obs, self._rews, self._flags = _views(raws, n_envs, self._obs_shape, self._act_shape)
        bounds = np.linspace(0, n_envs, n_workers + 1).round().astype(int)
        self._groups = [range(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        ctx = worker_context(start_method)
        self._conns, self._procs = [], []
        for group in self._groups:
            parent, child = ctx.Pipe()
            fns = CloudpickleWrapper([env_fns[i] for i in group])
            proc = ctx.Process(target=_worker, args=(child, fns, group.start, n_envs, raws, self._obs_shape, self._act_shape),
                               daemon=True)
            proc.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(proc)
        self._closed = False
        super().__init__(n_envs, observation_space, action_space)

    # ---- stepping -------------------------------------------------------------------
    def step_async(self, actions: np.ndarray) -> None:
        _check_finite(actions)
        self._actions[:] = np.asarray(actions).reshape(self._actions.shape)
        for conn in self._conns:
            conn.send((_STEP, None))

    def step_wait(self) -> Any:
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for conn in self._conns:
            for i, info, reset_info in conn.recv():
                infos[i] = info
                if reset_info is not None:
                    self.reset_infos[i] = reset_info
        flags = self._flags
        for i in range(self.num_envs):
            infos[i]["TimeLimit.truncated"] = bool(flags[i, 1] and not flags[i, 0])
        return self._obs.copy(), self._rews.copy(), flags[:, 0] | flags[:, 1], infos

    def reset(self) -> Any:
        for conn, group in zip(self._conns, self._groups, strict=True):
            conn.send((_RESET, [(self._seeds[i], self._options[i]) for i in group]))
        for conn, group in zip(self._conns, self._groups, strict=True):
            for i, info in zip(group, conn.recv(), strict=True):
                self.reset_infos[i] = info
        self._reset_seeds()
        self._reset_options()
        return self._obs.copy()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        for conn in self._conns:
            try:
                conn.send((_CLOSE, None))
            except (BrokenPipeError, EOFError):
                pass
        for proc in self._procs:
            proc.join(timeout=10)

    # ---- the rest of the VecEnv API: one call per worker ---------------------------
    def _call(self, fn: Callable[[gym.Env], Any], indices: Any) -> list[Any]:
        wanted = list(self._get_indices(indices))
        sent = []
        for conn, group in zip(self._conns, self._groups, strict=True):
            mine = [i for i in wanted if i in group]
            if mine:
                conn.send((_CALL, (CloudpickleWrapper(fn), mine)))
                sent.append((conn, mine))
        results: dict[int, Any] = {}
        for conn, mine in sent:
            results.update(zip(mine, conn.recv(), strict=True))
        return [results[i] for i in wanted]

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return self._call(lambda env: env.get_wrapper_attr(attr_name), indices)

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        self._call(lambda env: setattr(env, attr_name, value), indices)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        return self._call(lambda env: env.get_wrapper_attr(method_name)(*method_args, **method_kwargs), indices)

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        from stable_baselines3.common import env_util

        return self._call(lambda env: env_util.is_wrapped(env, wrapper_class), indices)

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs
