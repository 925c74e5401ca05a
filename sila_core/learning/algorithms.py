"""The learners: the training envs and the SB3 model a `TrainConfig` describes."""

from __future__ import annotations

import functools
import warnings
from dataclasses import replace
from typing import Any

import gymnasium as gym
from stable_baselines3.common.vec_env import VecEnvWrapper

from sila_core.env import EnvConfig, ImitationEnv
from sila_core.errors import ConfigError
from sila_core.learning.config import ACTIVATIONS, TrainConfig
from sila_core.learning.features import FeatureWrapper
from sila_core.learning.motion_mix import MotionMix, MotionResampler
from sila_core.learning.normalize import vec_normalize_class
from sila_core.learning.train_reward import WindowedVelocityReward
from sila_core.model.hands import hand_model
from sila_core.motion import ReferenceMotion


def algo_class(algo: str) -> Any:
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


@functools.cache
def residual_sac_class() -> Any:
    from stable_baselines3 import SAC

    class ResidualSAC(SAC):
        """SAC whose actor waits `actor_delay_updates` gradient steps (critic burn-in) and
        learns at `actor_lr_scale` times the critic's rate.

        Residual SAC starts at its zero point; an actor that follows a critic fitted on a few
        thousand samples walks away from it. Zero learning rate leaves Adam's step exactly zero.
        With `compiled_update` the gradient steps, replay sampling and exploration actions run
        through sila_core.learning.sac_update. Saved zips load with SAC.load.
        """

        actor_delay_updates: int = 0
        actor_lr_scale: float = 1.0
        compiled_update: bool = False  # TrainConfig.compiled_update
        overlap_updates: bool = False  # TrainConfig.overlap_updates
        _sac_update: Any = None  # the compiled step, built on first use; never saved
        _pending_batches: tuple[Any, ...] | list[Any] = ()  # overlap_updates: replay batches still to learn from

        def _update_learning_rate(self, optimizers: Any) -> None:
            super()._update_learning_rate(optimizers)
            scale = 0.0 if self._n_updates < self.actor_delay_updates else self.actor_lr_scale
            for group in self.actor.optimizer.param_groups:
                group["lr"] = group["lr"] * scale

        def _compiled(self) -> Any:
            """The compiled step, or None (compiled_update off, or no C++ compiler here)."""
            if self._sac_update is None and self.compiled_update:
                from sila_core.learning.sac_update import SACUpdate, compiler_missing

                if (missing := compiler_missing()) is not None:
                    # SB3's own step: the same step eagerly, slower, equal up to float rounding.
                    warnings.warn(f"compiled_update: {missing}; SAC runs SB3's own gradient step instead", stacklevel=3)
                    self.compiled_update = self.overlap_updates = False
                    return None
                self._sac_update = SACUpdate(self)
            return self._sac_update

        def train(self, gradient_steps: int, batch_size: int = 64) -> None:
            if self._compiled() is None:
                return super().train(gradient_steps, batch_size)
            if self.overlap_updates:
                # Steps the last collection did not take run now; these run during the next one,
                # on batches drawn now (the same draws as SB3's, in its order).
                self.run_pending_updates(len(self._pending_batches))
                self._pending_batches = self._compiled().sample(gradient_steps, batch_size)
            else:
                self._run_updates(self._compiled().sample(gradient_steps, batch_size))
            return None

        def run_pending_updates(self, n: int = 1) -> None:
            if n > 0 and self._pending_batches:
                batches, self._pending_batches = self._pending_batches[:n], self._pending_batches[n:]
                self._run_updates(batches)

        def _run_updates(self, batches: list[Any]) -> None:
            # No set_training_mode: nothing in these networks depends on it (SACUpdate runs only
            # Linear layers and activations), and it walks every module on each call.
            self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
            critic_loss, actor_loss, ent_coef = self._compiled().train_on(batches)
            self._n_updates += len(batches)
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            self.logger.record("train/ent_coef", ent_coef)
            self.logger.record("train/actor_loss", actor_loss)
            self.logger.record("train/critic_loss", critic_loss)

        def _setup_learn(self, *args: Any, **kwargs: Any) -> Any:
            if self.overlap_updates and self.env is not None and not isinstance(self.env, UpdateWhileStepping):
                self.env = UpdateWhileStepping(self.env, self)
            return super()._setup_learn(*args, **kwargs)

        def learn(self, *args: Any, **kwargs: Any) -> Any:
            out = super().learn(*args, **kwargs)
            self.run_pending_updates(len(self._pending_batches))  # the model learn returns has every update
            return out

        def _sample_action(self, learning_starts: int, action_noise: Any = None, n_envs: int = 1) -> Any:
            if action_noise is not None or self.num_timesteps < learning_starts or self._compiled() is None:
                return super()._sample_action(learning_starts, action_noise, n_envs)
            # SB3's exploration step, SACUpdate.act in place of policy.predict.
            scaled = self.policy.scale_action(self._sac_update.act(self._last_obs))
            return self.policy.unscale_action(scaled), scaled

        def _excluded_save_params(self) -> list[str]:
            return [*super()._excluded_save_params(), "_sac_update", "_pending_batches"]

    return ResidualSAC


class UpdateWhileStepping(VecEnvWrapper):
    """Runs one of the learner's pending gradient steps between sending the actions and waiting
    for the env workers' results (ResidualSAC with overlap_updates)."""

    def __init__(self, venv: Any, learner: Any) -> None:
        super().__init__(venv)
        self.learner = learner

    def step_async(self, actions: Any) -> None:
        self.venv.step_async(actions)
        self.learner.run_pending_updates(1)

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        return self.venv.step_wait()


class EnvFactory:
    """Builds one training env (its wrappers in order)."""

    def __init__(
        self, motion: ReferenceMotion, config: EnvConfig, features: str, reward_offset: float = 0.0,
        velocity_window: int = 1, step_info: bool = False, motion_mix: MotionMix | None = None,
    ) -> None:
        self.motion = motion
        self.motion_mix = motion_mix
        self.step_info = step_info
        self.config = config
        self.features = features
        self.reward_offset = reward_offset
        self.velocity_window = velocity_window

    def __call__(self) -> Any:
        import torch
        from stable_baselines3.common.monitor import Monitor

        torch.set_num_threads(1)  # workers only step physics; never let torch spawn threads there
        # By default no per-step info dict: nothing in training reads the reward terms from it.
        env: Any = ImitationEnv(self.motion, self.config, step_info=self.step_info)
        if self.motion_mix is not None:
            env = MotionResampler(env, self.motion_mix)
        if self.velocity_window > 1:
            env = WindowedVelocityReward(env, self.velocity_window)
        if self.features != "none":
            env = FeatureWrapper(env, self.features)
        env = Monitor(env)  # records the true episode rewards
        if self.reward_offset:
            env = gym.wrappers.TransformReward(env, lambda r, b=self.reward_offset: r - b)
        return env


def make_vec_env(config: TrainConfig, motion: ReferenceMotion, workers: int | None = None) -> Any:
    """The training envs, with observation normalisation if configured. workers (default
    config.env_workers) 0: stepped in this process; n >= 1: in n worker processes
    (sila_core.learning.vec_env), with the same numbers. With config.async_rollouts, those envs
    live in the rollout worker (sila_core.learning.async_ppo) and this is its handle."""
    if config.async_rollouts:
        from sila_core.learning.async_ppo import AsyncRolloutEnv

        probe = local_vec_env(replace(config, n_envs=1, env_workers=0), motion, 0)
        return AsyncRolloutEnv(functools.partial(local_vec_env, config, motion, workers), config.n_envs,
                               int(config.algo_params.get("n_steps", 2048)), config.seed, probe)
    return local_vec_env(config, motion, workers)


def local_vec_env(config: TrainConfig, motion: ReferenceMotion, workers: int | None = None) -> Any:
    """make_vec_env's envs, in this process or its env workers, whatever config.async_rollouts says."""
    workers = config.env_workers if workers is None else workers
    from sila_core.learning.vec_env import InProcessVecEnv, SharedMemoryVecEnv

    env_config = config.env if config.train_reward is None else replace(config.env, reward=config.train_reward)
    fns = [
        EnvFactory(motion, env_config, config.policy_features, config.reward_offset, config.train_velocity_window,
                   motion_mix=config.motion_mix)
        for _ in range(config.n_envs)
    ]
    # In-process by default: one policy forward serves all envs, and SB3's SubprocVecEnv (a pipe
    # round trip per env, ~0.6 ms) costs more than an env step (~0.15 ms); the shared-memory
    # workers pay one small message per worker per step instead.
    venv = SharedMemoryVecEnv(fns, workers) if workers else InProcessVecEnv(fns)
    if config.normalize_observations:
        # Rewards are already in [0, 1] per step; normalising them would only add noise.
        normalize = vec_normalize_class(config.pool_joint_scales, hand_model(config.env.sim.hand_model).num_joints)
        venv = normalize(venv, norm_obs=True, norm_reward=False, gamma=float(config.algo_params.get("gamma", 0.99)))
    return venv


def model_class(config: TrainConfig) -> Any:
    """The SB3 class that trains `config` (and loads its checkpoints to go on training)."""
    if config.algo == "sac":
        return residual_sac_class()
    if config.async_rollouts:
        from sila_core.learning.async_ppo import AsyncPPO

        return AsyncPPO
    return algo_class(config.algo)


def build_model(config: TrainConfig, venv: Any) -> Any:
    """The SB3 model for `config` on `venv`, with SiLa's special keys applied."""
    import torch
    from stable_baselines3.common.logger import Logger

    # torch.distributions checks every Gaussian's parameters and samples (~15% of a rollout
    # step's policy forward here). The numbers are the same without; a NaN action still stops
    # training: the training vec envs refuse non-finite actions.
    torch.distributions.Distribution.set_default_validate_args(False)
    params = dict(config.algo_params)
    policy_kwargs: dict[str, Any] = {"activation_fn": getattr(torch.nn, ACTIVATIONS[config.activation])}
    hs = list(config.hidden_sizes)
    policy_kwargs["net_arch"] = {"pi": hs, "vf": hs} if config.algo == "ppo" else {"pi": hs, "qf": hs}
    log_std_init = params.pop("log_std_init", None)
    lr_final, lr_anneal_steps = params.pop("learning_rate_final", None), params.pop("learning_rate_anneal_steps", None)
    if lr_final is not None:
        from stable_baselines3.common.utils import LinearSchedule

        # SB3 schedules run on the fraction of learn()'s total_timesteps; convert env steps to it
        # (above 1 when the anneal outlasts the run: the rate then ends part-way down).
        lr0 = float(params.get("learning_rate", 3e-4))
        end_fraction = lr_anneal_steps / max(config.total_steps, 1)
        params["learning_rate"] = LinearSchedule(lr0, float(lr_final), end_fraction)
    action_init_gain = params.pop("action_init_gain", None)
    weight_decay = params.pop("weight_decay", None)
    if config.algo == "ppo" and log_std_init is not None:
        policy_kwargs["log_std_init"] = float(log_std_init)
    if weight_decay:
        policy_kwargs["optimizer_kwargs"] = {"weight_decay": float(weight_decay)}
    if config.algo == "sac" and isinstance(params.get("train_freq"), list):
        params["train_freq"] = tuple(params["train_freq"])
    actor_delay = int(params.pop("actor_delay_updates", 0))
    actor_lr_scale = float(params.pop("actor_lr_scale", 1.0))
    klass = model_class(config)
    policy: Any = "MlpPolicy"
    if config.per_joint_actor is not None:
        from sila_core.learning import policies

        policy = policies.PerJointSACPolicy if config.algo == "sac" else policies.PerJointActorCriticPolicy
        policy_kwargs["joint_net_arch"] = list(config.per_joint_actor)
    model = klass(policy, venv, seed=config.seed, device="cpu", verbose=0, policy_kwargs=policy_kwargs, **params)
    # A logger with no outputs: SB3's default creates an empty SB3-<date> folder in /tmp per learn().
    model.set_logger(Logger(folder=None, output_formats=[]))
    if config.algo == "sac":
        model.actor_delay_updates, model.actor_lr_scale = actor_delay, actor_lr_scale
        model.compiled_update, model.overlap_updates = config.compiled_update, config.overlap_updates
        if config.compiled_update:
            from sila_core.learning.sac_update import unsupported_reason

            if (reason := unsupported_reason(model)) is not None:
                raise ConfigError(f"compiled_update: not available for this SAC model ({reason}), expected compiled_update false")
    with torch.no_grad():
        if config.algo == "sac":
            actor = model.policy.actor
            if action_init_gain is not None:
                # Residual SAC should start at its zero point: a near-zero mean layer makes the
                # initial deterministic action ~0 (PPO gets this from SB3's gain-0.01 init).
                torch.nn.init.orthogonal_(actor.mu.weight, gain=float(action_init_gain))
                actor.mu.bias.zero_()
            if log_std_init is not None:
                # SB3's SAC ignores log_std_init without gSDE; start the exploration noise small
                # by setting the bias of the state-dependent log-std head instead.
                actor.log_std.weight.mul_(0.01)
                actor.log_std.bias.fill_(float(log_std_init))
        elif action_init_gain is not None:
            torch.nn.init.orthogonal_(model.policy.action_net.weight, gain=float(action_init_gain))
            model.policy.action_net.bias.zero_()
    return model
