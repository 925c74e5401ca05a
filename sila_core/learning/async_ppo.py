"""PPO whose rollouts run in a worker process while the learner updates (TrainConfig.async_rollouts).

SB3's PPO alternates: collect a rollout with the policy, then update on it, with one core idle
half of the time on a two-core host. Here one worker process owns the training envs and a copy of
the policy's actor and collects rollout k+1 while this process updates on rollout k, so rollout
k+1 comes from the policy before that update: one update stale, always exactly one (the schedule
does not depend on timing, so the same seed gives the same run).

The staleness is corrected as in decoupled PPO (Hilton et al., "Batch size-invariance for policy
optimization", 2021): the clipped ratio is taken against the *proximal* policy, the weights at the
start of this update, and each sample's surrogate is weighted by proximal / behaviour probability.
An update then moves the policy as far from where it starts as SB3's does; clipping against the
behaviour policy instead would spend part of the trust region on the step already taken. Values
and advantages come from the current critic. With no staleness the update is SB3's PPO.train,
minibatch for minibatch (tested).

    worker: reset -> collect(θ0) -> collect(θ0) -> collect(θ1) -> collect(θ2) ...
    learner:                     update(R0)    -> update(R1)  -> update(R2) ...
"""

from __future__ import annotations

import multiprocessing.util as mp_util
import pickle
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import cloudpickle
import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper

from sila_core.learning.vec_env import _shared, worker_context

_RESET, _COLLECT, _CALL, _CLOSE = 0, 1, 2, 3


class _Rollout(NamedTuple):
    """One rollout as the worker wrote it (views into shared memory, valid until the next begin_collect)."""

    observations: np.ndarray  # (n_steps, n_envs, *obs_shape), normalised as the policy saw them
    actions: np.ndarray  # (n_steps, n_envs, act_dim), before clipping to the action space
    rewards: np.ndarray  # (n_steps, n_envs)
    episode_starts: np.ndarray  # (n_steps, n_envs)
    behaviour_log_probs: np.ndarray  # (n_steps, n_envs)
    last_obs: np.ndarray  # (n_envs, *obs_shape)
    last_dones: np.ndarray  # (n_envs,)
    truncations: list[tuple[int, int, np.ndarray]]  # (step, env, terminal observation) at time limits


def _shapes(n_steps: int, n_envs: int, obs_shape: tuple[int, ...], act_dim: int) -> list[tuple[int, ...]]:
    """The shared arrays' shapes, in _Rollout's order (all float32)."""
    return [(n_steps, n_envs, *obs_shape), (n_steps, n_envs, act_dim), (n_steps, n_envs), (n_steps, n_envs),
            (n_steps, n_envs), (n_envs, *obs_shape), (n_envs,)]


def _buffers(raws: Sequence[Any], n_steps: int, n_envs: int, obs_shape: tuple[int, ...], act_dim: int) -> list[np.ndarray]:
    shapes = _shapes(n_steps, n_envs, obs_shape, act_dim)
    return [np.frombuffer(r, dtype=np.float32, count=int(np.prod(s))).reshape(s) for r, s in zip(raws, shapes, strict=True)]


def _rms_state(rms: Any) -> tuple[np.ndarray, np.ndarray, float] | None:
    """VecNormalize's running statistics as plain values, to cross the pipe (None without them)."""
    return None if rms is None else (rms.mean.copy(), rms.var.copy(), float(rms.count))


def _load_rms(rms: Any, state: tuple[np.ndarray, np.ndarray, float] | None) -> None:
    if rms is not None and state is not None:
        rms.mean, rms.var, rms.count = state


def _worker(conn: Any, payload: CloudpickleWrapper, raws: Sequence[Any]) -> None:
    import torch
    from threadpoolctl import threadpool_limits

    from sila_core.learning.rollout_policy import NumpyActor

    make_venv, policy_bytes, n_steps, seed = payload.var
    torch.set_num_threads(1)
    # OpenBLAS would otherwise spread the actor's small matmuls over every core (15x slower at 256 wide).
    threadpool_limits(1)
    try:
        policy = cloudpickle.loads(policy_bytes)
        actor = NumpyActor(policy, seed)
        venv = make_venv()
    except Exception as exc:  # say why to the first request, then stop
        conn.recv()
        conn.send(("error", type(exc).__name__, str(exc)))
        conn.close()
        return
    obs_shape, act_dim = tuple(venv.observation_space.shape), int(np.prod(venv.action_space.shape))
    obs_buf, act_buf, rew_buf, start_buf, logp_buf, last_obs_buf, last_done_buf = _buffers(
        raws, n_steps, venv.num_envs, obs_shape, act_dim)
    low, high = venv.action_space.low, venv.action_space.high
    last_obs, last_starts = None, None
    try:
        while True:
            cmd, arg = conn.recv()
            try:
                if cmd == _RESET:
                    seed0, stats = arg
                    if seed0 is not None:
                        venv.seed(seed0)
                    _load_rms(getattr(venv, "obs_rms", None), stats)
                    last_obs = venv.reset()
                    last_starts = np.ones(venv.num_envs, dtype=np.float32)
                    reply: Any = last_obs
                elif cmd == _COLLECT:
                    policy.load_state_dict({k: torch.from_numpy(v) for k, v in arg.items()})
                    actor.load(policy)
                    truncations = []
                    for t in range(n_steps):
                        actions_np, logp = actor.sample(last_obs)
                        new_obs, rewards, dones, infos = venv.step(np.clip(actions_np, low, high))
                        obs_buf[t], act_buf[t], rew_buf[t] = last_obs, actions_np.reshape(act_buf[t].shape), rewards
                        start_buf[t], logp_buf[t] = last_starts, logp
                        for i in np.flatnonzero(dones):
                            if infos[i].get("terminal_observation") is not None and infos[i].get("TimeLimit.truncated", False):
                                truncations.append((t, int(i), np.asarray(infos[i]["terminal_observation"], dtype=np.float32)))
                        last_obs, last_starts = new_obs, dones.astype(np.float32)
                    last_obs_buf[:], last_done_buf[:] = last_obs, last_starts
                    reply = (truncations, _rms_state(getattr(venv, "obs_rms", None)))
                elif cmd == _CALL:
                    reply = arg.var(venv)
                else:
                    break
                msg: tuple = ("ok", reply)
            except Exception as exc:  # the learner re-raises it: a diverged policy, a broken env
                msg = ("error", type(exc).__name__, str(exc))
            try:
                conn.send(msg)
            except (pickle.PicklingError, TypeError, AttributeError) as exc:  # pickling fails before anything is sent
                conn.send(("error", type(exc).__name__, f"the reply cannot be pickled: {exc}"))
    except (KeyboardInterrupt, EOFError, BrokenPipeError, ConnectionResetError):
        pass  # Ctrl-C, or the learner has gone: nothing is waiting for this worker
    finally:
        venv.close()
        conn.close()


def _stop_worker(conn: Any, proc: Any) -> None:
    try:
        conn.send((_CLOSE, None))
    except (BrokenPipeError, EOFError, OSError):
        pass
    proc.join(timeout=10)
    if proc.is_alive():
        proc.kill()
        proc.join()
    conn.close()


class AsyncRolloutEnv(VecEnv):
    """This process's handle on the worker that owns the training envs.

    A VecEnv to SB3 (spaces, seeding, reset, attribute calls), and VecNormalize's statistics
    (`obs_rms`, `epsilon`, `clip_obs`) as of the last collected rollout, for evaluation and
    checkpoints. It does not step: AsyncPPO asks it for whole rollouts."""

    def __init__(self, make_venv: Callable[[], Any], n_envs: int, n_steps: int, seed: int, probe: Any,
                 start_method: str = "forkserver") -> None:
        # `probe`: a vec env like make_venv's (one env is enough), for its spaces and normalisation
        # settings; closed here.
        observation_space, action_space = probe.observation_space, probe.action_space
        rms = getattr(probe, "obs_rms", None)
        self.obs_rms = None if rms is None else type(rms)(shape=rms.mean.shape)
        self.epsilon = float(getattr(probe, "epsilon", 1e-8))
        self.clip_obs = float(getattr(probe, "clip_obs", 10.0))
        self.pool_joint_scales = bool(getattr(probe, "pool_joint_scales", False))
        self._render_mode = probe.get_attr("render_mode")[0]  # VecEnv.__init__ asks before there is a worker
        probe.close()
        self._make_venv, self._n_steps, self._seed, self._start_method = make_venv, n_steps, seed, start_method
        obs_shape, act_dim = tuple(observation_space.shape), int(np.prod(action_space.shape))
        self._raws = [_shared(s, np.float32)[0] for s in _shapes(n_steps, n_envs, obs_shape, act_dim)]
        self._views = _buffers(self._raws, n_steps, n_envs, obs_shape, act_dim)
        self._conn: Any = None
        self._proc: Any = None
        self._pending = False
        self._closed = False
        super().__init__(n_envs, observation_space, action_space)

    # ---- the worker -------------------------------------------------------------------
    def start_worker(self, policy: Any) -> None:
        """Start the worker with a copy of `policy` (its actor collects; its weights follow each collect)."""
        if self._closed:
            raise RuntimeError("AsyncRolloutEnv: closed, expected a new vec env (make_vec_env) to train again")
        if self._proc is not None:
            return
        ctx = worker_context(self._start_method)
        parent, child = ctx.Pipe()
        payload = CloudpickleWrapper((self._make_venv, cloudpickle.dumps(policy), self._n_steps, self._seed))
        # Not a daemon, so that it may start env workers of its own (TrainConfig.env_workers); the
        # finaliser stops it before multiprocessing joins children at exit, should nobody close this.
        proc = ctx.Process(target=_worker, args=(child, payload, self._raws), daemon=False)
        proc.start()
        child.close()
        self._proc, self._conn = proc, parent
        self._finalizer = mp_util.Finalize(self, _stop_worker, args=(parent, proc), exitpriority=10)

    def _request(self, cmd: int, arg: Any) -> Any:
        self._conn.send((cmd, arg))
        return self._reply()

    def _reply(self) -> Any:
        try:
            msg = self._conn.recv()
        except (EOFError, ConnectionResetError):
            raise RuntimeError("rollout worker: exited unexpectedly, expected it to answer") from None
        if msg[0] == "error":
            _, kind, text = msg
            raise (ValueError if kind == "ValueError" else RuntimeError)(f"rollout worker: {kind}: {text}")
        return msg[1]

    def begin_collect(self, policy: Any) -> None:
        """Start collecting the next rollout with `policy`'s current weights; returns at once."""
        if self._pending:
            raise RuntimeError("begin_collect: a rollout is already being collected, expected end_collect first")
        try:
            self._conn.send((_COLLECT, {k: v.detach().cpu().numpy().copy() for k, v in policy.state_dict().items()}))
        except (BrokenPipeError, ConnectionResetError):
            raise RuntimeError("rollout worker: exited unexpectedly, expected it to collect") from None
        self._pending = True

    @property
    def collecting(self) -> bool:
        return self._pending

    def end_collect(self) -> _Rollout:
        """Wait for the rollout begun by begin_collect."""
        if not self._pending:
            raise RuntimeError("end_collect: no rollout is being collected, expected begin_collect first")
        self._pending = False
        truncations, stats = self._reply()
        _load_rms(self.obs_rms, stats)
        return _Rollout(*self._views, truncations)

    # ---- VecEnv ---------------------------------------------------------------------
    def reset(self) -> Any:
        if self._proc is None:
            raise RuntimeError("AsyncRolloutEnv.reset: no worker yet, expected AsyncPPO to start it")
        if self._pending:  # a rollout begun before a reset is not used (its observations stay in the statistics)
            self.end_collect()
        obs = self._request(_RESET, (self._seeds[0], _rms_state(self.obs_rms)))
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        raise RuntimeError("AsyncRolloutEnv: steps only through AsyncPPO's rollouts, expected AsyncPPO.learn")

    def step_wait(self) -> Any:
        raise RuntimeError("AsyncRolloutEnv: steps only through AsyncPPO's rollouts, expected AsyncPPO.learn")

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._proc is None:
            return
        try:
            if self._pending:
                self.end_collect()
        except (RuntimeError, ValueError):
            pass
        self._finalizer()  # _stop_worker, once

    def _call(self, fn: Callable[[Any], Any]) -> Any:
        if self._proc is None:
            raise RuntimeError("AsyncRolloutEnv: no worker yet, expected AsyncPPO to start it")
        if self._pending:
            raise RuntimeError("AsyncRolloutEnv: the worker is collecting a rollout, expected a call between rollouts")
        return self._request(_CALL, CloudpickleWrapper(fn))

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        if self._proc is None and attr_name == "render_mode":
            return [self._render_mode] * len(list(self._get_indices(indices)))
        return self._call(lambda venv: venv.get_attr(attr_name, indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        self._call(lambda venv: venv.set_attr(attr_name, value, indices))

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        return self._call(lambda venv: venv.env_method(method_name, *method_args, indices=indices, **method_kwargs))

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        if self._proc is None:  # SB3 asks before learn(); the worker's envs are the factory's, Monitor included
            from stable_baselines3.common.monitor import Monitor

            return [wrapper_class is Monitor] * len(list(self._get_indices(indices)))
        return self._call(lambda venv: venv.env_is_wrapped(wrapper_class, indices))

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs


class _Samples(NamedTuple):
    observations: Any
    actions: Any
    old_values: Any
    old_log_prob: Any  # the proximal policy's
    advantages: Any
    returns: Any
    weights: Any  # proximal / behaviour probability


class ProximalRolloutBuffer(RolloutBuffer):
    """RolloutBuffer whose log_probs are the proximal policy's, with a weight per sample."""

    def reset(self) -> None:
        super().reset()
        self.weights = np.ones((self.buffer_size, self.n_envs), dtype=np.float32)

    def get(self, batch_size: int | None = None) -> Any:
        if not self.generator_ready:  # the parent flattens its arrays on the first get()
            self.weights = self.swap_and_flatten(self.weights)
        return super().get(batch_size)

    def _get_samples(self, batch_inds: np.ndarray, env: Any = None) -> _Samples:
        s = super()._get_samples(batch_inds, env)
        return _Samples(*s, weights=self.to_torch(self.weights[batch_inds].flatten()))


class AsyncPPO(PPO):
    """SB3's PPO with rollouts collected by AsyncRolloutEnv's worker during the update before.

    Saved zips load with PPO.load (the policy and hyperparameters are PPO's)."""

    def _setup_model(self) -> None:
        # Also when loading a zip saved by SB3's PPO, which names its own buffer class.
        self.rollout_buffer_class = ProximalRolloutBuffer
        super()._setup_model()

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "rollout_buffer_class"]

    def _setup_learn(self, *args: Any, **kwargs: Any) -> Any:
        if isinstance(self.env, AsyncRolloutEnv):
            self.env.start_worker(self.policy)
        return super()._setup_learn(*args, **kwargs)

    def collect_rollouts(self, env: Any, callback: Any, rollout_buffer: Any, n_rollout_steps: int) -> bool:
        import torch as th

        if not isinstance(env, AsyncRolloutEnv):
            raise TypeError(f"AsyncPPO: env is {type(env).__name__}, expected an AsyncRolloutEnv")
        if n_rollout_steps != rollout_buffer.buffer_size:
            raise ValueError(f"AsyncPPO: n_rollout_steps {n_rollout_steps}, expected the buffer's {rollout_buffer.buffer_size}")
        self.policy.set_training_mode(False)
        if not env.collecting:  # the first rollout: the one after it comes from the same weights
            env.begin_collect(self.policy)
        data = env.end_collect()
        rollout_buffer.reset()
        n_steps, n_envs = data.rewards.shape
        rollout_buffer.observations[:] = data.observations
        rollout_buffer.actions[:] = data.actions
        rollout_buffer.episode_starts[:] = data.episode_starts
        rewards = data.rewards.copy()
        behaviour = data.behaviour_log_probs.copy()
        last_obs, last_dones = data.last_obs.copy(), data.last_dones.copy()
        env.begin_collect(self.policy)  # the next rollout runs while this one is learned from

        callback.on_rollout_start()
        with th.no_grad():
            obs = th.as_tensor(rollout_buffer.observations.reshape(n_steps * n_envs, *rollout_buffer.obs_shape))
            act = th.as_tensor(rollout_buffer.actions.reshape(n_steps * n_envs, -1))
            values, log_prob, _ = self.policy.evaluate_actions(obs, act)
            if data.truncations:  # time limits: bootstrap with the current critic, as SB3 does
                terminal_values = self.policy.predict_values(th.as_tensor(np.stack([o for _, _, o in data.truncations])))
                for (t, i, _), v in zip(data.truncations, terminal_values.flatten().numpy(), strict=True):
                    rewards[t, i] += self.gamma * v
            last_values = self.policy.predict_values(th.as_tensor(last_obs))
        rollout_buffer.rewards[:] = rewards
        rollout_buffer.values[:] = values.numpy().reshape(n_steps, n_envs)
        proximal = log_prob.numpy().reshape(n_steps, n_envs)
        rollout_buffer.log_probs[:] = proximal
        rollout_buffer.weights[:] = np.exp(proximal - behaviour)
        rollout_buffer.pos, rollout_buffer.full = n_steps, True
        for _ in range(n_steps):
            self.num_timesteps += n_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
        rollout_buffer.compute_returns_and_advantage(last_values=last_values, dones=last_dones)
        callback.update_locals(locals())
        callback.on_rollout_end()
        return True

    def train(self) -> None:
        """SB3's PPO.train with the surrogate clipped against the proximal policy and each
        sample weighted by proximal / behaviour probability (about 1 without staleness)."""
        import torch as th
        import torch.nn.functional as F

        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)
        clip_range_vf = None if self.clip_range_vf is None else self.clip_range_vf(self._current_progress_remaining)
        continue_training = True
        pg_losses, value_losses, entropy_losses, clip_fractions = [], [], [], []
        for _ in range(self.n_epochs):
            approx_kls = []  # SB3 logs the last epoch's
            for data in self.rollout_buffer.get(self.batch_size):
                values, log_prob, entropy = self.policy.evaluate_actions(data.observations, data.actions)
                values = values.flatten()
                advantages = data.advantages
                if self.normalize_advantage and len(advantages) > 1:
                    advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
                ratio = th.exp(log_prob - data.old_log_prob)
                surrogate = th.min(advantages * ratio, advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range))
                policy_loss = -(data.weights * surrogate).mean()
                if clip_range_vf is None:
                    values_pred = values
                else:
                    values_pred = data.old_values + th.clamp(values - data.old_values, -clip_range_vf, clip_range_vf)
                value_loss = F.mse_loss(data.returns, values_pred)
                entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
                loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss
                with th.no_grad():  # SB3's diagnostics, here against the proximal policy
                    approx_kl = th.mean((ratio - 1) - (log_prob - data.old_log_prob)).item()
                    clip_fractions.append(th.mean((th.abs(ratio - 1) > clip_range).float()).item())
                pg_losses.append(policy_loss.item())
                value_losses.append(value_loss.item())
                entropy_losses.append(entropy_loss.item())
                approx_kls.append(approx_kl)
                if self.target_kl is not None:
                    if approx_kl > 1.5 * self.target_kl:
                        continue_training = False
                        break
                self.policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
            self._n_updates += 1
            if not continue_training:
                break
        from stable_baselines3.common.utils import explained_variance

        buf = self.rollout_buffer
        self.logger.record("train/entropy_loss", np.mean(entropy_losses))
        self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
        self.logger.record("train/value_loss", np.mean(value_losses))
        self.logger.record("train/approx_kl", np.mean(approx_kls))
        self.logger.record("train/clip_fraction", np.mean(clip_fractions))
        self.logger.record("train/loss", loss.item())
        self.logger.record("train/explained_variance", explained_variance(buf.values.flatten(), buf.returns.flatten()))
        # How far the one-update-stale behaviour policy was from the proximal one (all 1 when not at all).
        self.logger.record("train/behaviour_weight_std", float(np.std(buf.weights)))
        if hasattr(self.policy, "log_std"):
            self.logger.record("train/std", th.exp(self.policy.log_std).mean().item())
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/clip_range", clip_range)
