"""SAC's gradient step as one compiled function.

SB3's `SAC.train` runs each gradient step as hundreds of eager torch operations (the actor's
distribution objects, two critics and their targets, Adam over one tensor at a time, the Polyak
loop). On a CPU each costs microseconds whatever the tensor size: with 8/8 and 16/16 networks a
gradient step still took 5.4 ms. `SACUpdate` computes the same step, the same losses of the same
tensors in the same order, as one function that `torch.compile` turns into fused kernels around
the matrix products:

- the actor's squashed Gaussian is written out (SB3's `SquashedDiagGaussianDistribution` and
  torch's `Normal.log_prob`, term for term); its noise is drawn outside, in SB3's order (current
  observations, then next), from torch's generator, so a seed gives SB3's noise;
- the critics' and actor's gradients come from `torch.func.grad`; the critics are constants of
  the actor's loss, so no gradient is computed for them there (SB3 computes and discards it);
- Adam is torch's `Adam` (no weight decay, no AMSGrad) over all of a network's tensors at once,
  reading and writing the optimiser's own state, so checkpoints and SB3's own `train` carry on
  from it;
- a shared per-joint actor's one-hot joint inputs become a per-joint bias of its first layer:
  the same sum without multiplying the zeros.

Results equal SB3's step up to float rounding (tests/test_sac_update.py). `sample` draws a train
call's replay batches as SB3 does and gathers them in one pass; `act` is SB3's exploration action.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from torch import nn

from sila_core.learning.features import TRACKING_PHASE_INDEX, joint_channels
from sila_core.learning.policies import JointSharedHead, JointSharedTrunk

_ACTIVATIONS: dict[type[nn.Module], Callable[[th.Tensor], th.Tensor]] = {nn.ReLU: F.relu, nn.Tanh: th.tanh}
_LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))
_LOG_STD_MIN, _LOG_STD_MAX = -20, 2  # SB3's SAC actor clamps
_SQUASH_EPSILON = 1e-6  # SB3's SquashedDiagGaussianDistribution


def compiler_missing() -> str | None:
    """Why torch.compile cannot build CPU kernels here (no C++ compiler), or None."""
    if any(shutil.which(cxx) for cxx in ("g++", "c++", "clang++")):
        return None
    return "torch.compile needs a C++ compiler (g++, c++ or clang++) on PATH for CPU kernels"


def _is_flatten(extractor: nn.Module) -> bool:
    from stable_baselines3.common.torch_layers import FlattenExtractor

    return type(extractor) is FlattenExtractor and len(extractor._observation_space.shape) == 1


def unsupported_reason(model: Any) -> str | None:
    """Why `SACUpdate` cannot run `model`'s gradient step, or None when it can."""
    actor, critic = model.actor, model.critic
    if model.use_sde:
        return "gSDE exploration"
    if model.ent_coef_optimizer is not None:
        return "a learned ent_coef ('auto')"
    if model.target_update_interval != 1:
        return f"target_update_interval {model.target_update_interval} (only 1)"
    if model.n_steps != 1:
        return f"n_steps {model.n_steps} (only 1-step returns)"
    if not _is_flatten(actor.features_extractor) or not _is_flatten(critic.features_extractor):
        return "a features extractor other than SB3's Flatten"
    if len(model.batch_norm_stats):
        return "batch normalisation"
    for name, opt in (("actor", actor.optimizer), ("critic", critic.optimizer)):
        group = opt.param_groups[0]
        if type(opt) is not th.optim.Adam or len(opt.param_groups) != 1:
            return f"the {name}'s optimiser is not one torch Adam group"
        if group["weight_decay"] or group["amsgrad"] or group["maximize"] or isinstance(group["lr"], th.Tensor):
            return f"the {name}'s Adam options (only weight_decay 0, no amsgrad, no maximize)"
    try:
        _Forward.actor(actor), _Forward.critic(critic)
    except TypeError as err:
        return str(err)
    return None


class _Forward:
    """Plans of the networks' forward passes over flat parameter lists, read once from SB3's modules."""

    @staticmethod
    def sequential(seq: nn.Module, params: list[th.Tensor]) -> list[Any]:
        """[("linear", weight index), activation function, ...] for nn.Sequential of Linear + activations."""
        plan: list[Any] = []
        for layer in seq.children() if isinstance(seq, nn.Sequential) else [seq]:
            if type(layer) is nn.Linear:
                plan.append(("linear", len(params)))
                params += [layer.weight, layer.bias]
            elif type(layer) in _ACTIVATIONS:
                plan.append(_ACTIVATIONS[type(layer)])
            else:
                raise TypeError(f"a layer SACUpdate cannot run: {type(layer).__name__}")
        return plan

    @staticmethod
    def actor(actor: nn.Module) -> tuple[list[th.Tensor], dict[str, Any]]:
        params: list[th.Tensor] = []
        per_joint = isinstance(actor.latent_pi, JointSharedTrunk)
        trunk = actor.latent_pi.net if per_joint else actor.latent_pi
        plan = {"per_joint": per_joint, "trunk": _Forward.sequential(trunk, params)}
        if per_joint:
            if not plan["trunk"] or plan["trunk"][0] != ("linear", 0):
                raise TypeError("a per-joint actor whose trunk does not start with a Linear layer")
            if not (isinstance(actor.mu, JointSharedHead) and isinstance(actor.log_std, JointSharedHead)):
                raise TypeError("a per-joint actor without per-joint heads")
        for head in ("mu", "log_std"):
            module = getattr(actor, head)
            if type(module) not in (nn.Linear, JointSharedHead):
                raise TypeError(f"an actor {head} head SACUpdate cannot run: {type(module).__name__}")
            plan[head] = len(params)
            params += [module.weight, module.bias]
        return params, plan

    @staticmethod
    def critic(critic: nn.Module) -> tuple[list[th.Tensor], list[list[Any]]]:
        params: list[th.Tensor] = []
        return params, [_Forward.sequential(net, params) for net in critic.q_networks]


def _run(plan: list[Any], params: Sequence[th.Tensor], x: th.Tensor) -> th.Tensor:
    for step in plan:
        if isinstance(step, tuple):
            x = F.linear(x, params[step[1]], params[step[1] + 1])
        else:
            x = step(x)
    return x


class SACUpdate:
    """`SAC.train`'s gradient steps for `model`, compiled (or eager with compile=False)."""

    def __init__(self, model: Any, compile: bool = True) -> None:
        reason = unsupported_reason(model)
        if reason is not None:
            raise ValueError(f"SACUpdate cannot run this SAC model: {reason}")
        self.model = model
        # The parameter objects stay for the model's life (loading a checkpoint copies into them).
        self.actor_p, self.actor_plan = _Forward.actor(model.actor)
        self.critic_p, self.critic_plan = _Forward.critic(model.critic)
        self.target_p, _ = _Forward.critic(model.critic_target)
        # Per joint, where its inputs sit in the observation: the phase, then its channels.
        n = int(model.action_space.shape[0])
        self.joint_index = th.tensor([[TRACKING_PHASE_INDEX] + [ch.start + j for ch in joint_channels(n)]
                                      for j in range(n)])
        self.gamma, self.tau = float(model.gamma), float(model.tau)
        self.betas = {name: tuple(float(b) for b in opt.param_groups[0]["betas"])
                      for name, opt in (("actor", model.actor.optimizer), ("critic", model.critic.optimizer))}
        self.adam_eps = {name: float(opt.param_groups[0]["eps"])
                         for name, opt in (("actor", model.actor.optimizer), ("critic", model.critic.optimizer))}
        # The C++ wrapper calls the kernels without the Python wrapper's per-tensor work (views,
        # allocations and size checks, about a sixth of a gradient step here).
        options = {"cpp_wrapper": True}
        self.step_fn = th.compile(self._step, dynamic=False, options=options) if compile else self._step

    # -- the networks -----------------------------------------------------------------------------
    def _actor(self, p: Sequence[th.Tensor], obs: th.Tensor, noise: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        plan = self.actor_plan
        if plan["per_joint"]:
            x = obs[:, self.joint_index]  # (batch, joints, 1 + channels)
            w = p[0]
            # The first layer over [inputs, one-hot joint]: the one-hot picks a column of the weight.
            h = F.linear(x, w[:, : x.shape[-1]], p[1]) + w[:, x.shape[-1]:].T
            h = _run(plan["trunk"][1:], p, h)
            mean = F.linear(h, p[plan["mu"]], p[plan["mu"] + 1]).squeeze(-1)
            log_std = F.linear(h, p[plan["log_std"]], p[plan["log_std"] + 1]).squeeze(-1)
        else:
            h = _run(plan["trunk"], p, obs)
            mean = F.linear(h, p[plan["mu"]], p[plan["mu"] + 1])
            log_std = F.linear(h, p[plan["log_std"]], p[plan["log_std"] + 1])
        log_std = th.clamp(log_std, _LOG_STD_MIN, _LOG_STD_MAX)
        std = th.ones_like(mean) * log_std.exp()
        gaussian = mean + noise * std
        action = th.tanh(gaussian)
        log_prob = (-((gaussian - mean) ** 2) / (2 * std**2) - std.log() - _LOG_SQRT_2PI).sum(dim=1)
        log_prob = log_prob - th.sum(th.log(1 - action**2 + _SQUASH_EPSILON), dim=1)
        return action, log_prob.reshape(-1, 1)

    def _critics(self, p: Sequence[th.Tensor], obs: th.Tensor, action: th.Tensor) -> list[th.Tensor]:
        x = th.cat([obs, action], dim=1)
        return [_run(plan, p, x) for plan in self.critic_plan]

    @staticmethod
    def _adam(params: list[th.Tensor], grads: list[th.Tensor], exp_avg: list[th.Tensor], exp_avg_sq: list[th.Tensor],
              steps: list[th.Tensor], step_size: th.Tensor, bias_correction2_sqrt: th.Tensor, beta1: float, beta2: float,
              eps: float) -> None:
        """torch.optim.Adam's step (its single-tensor formula) over all tensors at once; the bias
        corrections come from outside, computed in double precision as torch computes them."""
        th._foreach_add_(steps, 1)
        th._foreach_lerp_(exp_avg, grads, 1 - beta1)
        th._foreach_mul_(exp_avg_sq, beta2)
        th._foreach_addcmul_(exp_avg_sq, grads, grads, 1 - beta2)
        denom = th._foreach_div(th._foreach_sqrt(exp_avg_sq), bias_correction2_sqrt)
        th._foreach_add_(denom, eps)
        update = th._foreach_div(exp_avg, denom)
        th._foreach_mul_(update, -step_size)
        th._foreach_add_(params, update)

    def _step(self, actor_p: list[th.Tensor], critic_p: list[th.Tensor], target_p: list[th.Tensor],
              actor_state: list[list[th.Tensor]], critic_state: list[list[th.Tensor]],
              obs: th.Tensor, actions: th.Tensor, rewards: th.Tensor, dones: th.Tensor, next_obs: th.Tensor,
              noise: th.Tensor, next_noise: th.Tensor, ent_coef: th.Tensor, adam: th.Tensor) -> th.Tensor:
        """One gradient step in place; returns (critic loss, actor loss)."""
        with th.no_grad():
            next_actions, next_log_prob = self._actor(actor_p, next_obs, next_noise)
            next_q = th.min(th.cat(self._critics(target_p, next_obs, next_actions), dim=1), dim=1, keepdim=True)[0]
            next_q = next_q - ent_coef * next_log_prob
            target_q = rewards + (1 - dones) * self.gamma * next_q

        def critic_loss(p: list[th.Tensor]) -> th.Tensor:
            return 0.5 * sum(F.mse_loss(q, target_q) for q in self._critics(p, obs, actions))

        critic_grads, critic_value = th.func.grad_and_value(critic_loss)(critic_p)
        with th.no_grad():
            self._adam(critic_p, critic_grads, *critic_state, adam[2], adam[3], *self.betas["critic"],
                       self.adam_eps["critic"])
        critics = [t.detach() for t in critic_p]  # after its step, as in SB3

        def actor_loss(p: list[th.Tensor]) -> th.Tensor:
            action, log_prob = self._actor(p, obs, noise)
            min_q = th.min(th.cat(self._critics(critics, obs, action), dim=1), dim=1, keepdim=True)[0]
            return (ent_coef * log_prob - min_q).mean()

        actor_grads, actor_value = th.func.grad_and_value(actor_loss)(actor_p)
        with th.no_grad():
            self._adam(actor_p, actor_grads, *actor_state, adam[0], adam[1], *self.betas["actor"],
                       self.adam_eps["actor"])
            th._foreach_mul_(target_p, 1 - self.tau)
            th._foreach_add_(target_p, critic_p, alpha=self.tau)
        return th.stack([critic_value.detach(), actor_value.detach()])

    # -- SAC.train --------------------------------------------------------------------------------
    @staticmethod
    def _adam_state(opt: th.optim.Optimizer, params: list[th.Tensor]) -> list[list[th.Tensor]]:
        """The optimiser's own state tensors (created as torch's Adam creates them)."""
        if sorted(map(id, params)) != sorted(id(p) for p in opt.param_groups[0]["params"]):
            raise ValueError("SACUpdate: the optimiser's parameters are not the network's")
        state: list[list[th.Tensor]] = [[], [], []]
        for p in params:
            s = opt.state[p]
            if not s:
                s["step"] = th.tensor(0.0, dtype=th.float32)
                s["exp_avg"] = th.zeros_like(p, memory_format=th.preserve_format)
                s["exp_avg_sq"] = th.zeros_like(p, memory_format=th.preserve_format)
            state[0].append(s["exp_avg"])
            state[1].append(s["exp_avg_sq"])
            state[2].append(s["step"])
        return state

    def train(self, gradient_steps: int, batch_size: int) -> tuple[float, float, float]:
        """`gradient_steps` steps of SAC.train; returns the mean critic loss, actor loss and ent_coef."""
        return self.train_on(self.sample(gradient_steps, batch_size))

    def train_on(self, batches: Sequence[Any]) -> tuple[float, float, float]:
        """One gradient step per replay batch (from `sample`), in order; returns as `train`.

        Reads the optimiser state anew each call, so a loaded checkpoint's is used."""
        model = self.model
        actor_p, critic_p, target_p = self.actor_p, self.critic_p, self.target_p
        actor_state = self._adam_state(model.actor.optimizer, actor_p)
        critic_state = self._adam_state(model.critic.optimizer, critic_p)
        optimizers = (model.actor.optimizer, actor_state), (model.critic.optimizer, critic_state)
        ent_coef = model.ent_coef_tensor
        dtype = actor_p[0].dtype
        losses = []
        for data in batches:
            # SB3 draws the current observations' noise first, then the next ones'.
            noise = th.empty(data.actions.shape, dtype=dtype).normal_()
            next_noise = th.empty(data.actions.shape, dtype=dtype).normal_()
            adam = []  # per network: Adam's step size and sqrt(bias correction 2), as torch's Adam has them
            for opt, state in optimizers:
                group, step = opt.param_groups[0], float(state[2][0]) + 1
                beta1, beta2 = group["betas"]
                adam += [group["lr"] / (1 - beta1**step), (1 - beta2**step) ** 0.5]
            # SB3's actor and critics cast observations to float32 (preprocess_obs); so do these.
            losses.append(self.step_fn(actor_p, critic_p, target_p, actor_state, critic_state,
                                       data.observations.to(dtype), data.actions, data.rewards, data.dones,
                                       data.next_observations.to(dtype), noise, next_noise, ent_coef,
                                       th.tensor(adam, dtype=th.float64)))
        critic_loss, actor_loss = th.stack(losses).mean(dim=0).tolist()
        return critic_loss, actor_loss, float(ent_coef)

    def sample(self, gradient_steps: int, batch_size: int) -> list[Any]:
        """The replay batches of `gradient_steps` calls of SB3's ReplayBuffer.sample, drawn in its
        order from numpy's generator, gathered and normalised in one pass (the statistics do not
        change within a train call)."""
        from stable_baselines3.common.buffers import ReplayBuffer
        from stable_baselines3.common.type_aliases import ReplayBufferSamples

        model, rb = self.model, self.model.replay_buffer
        env = model._vec_normalize_env
        if type(rb) is not ReplayBuffer or rb.optimize_memory_usage:
            return [rb.sample(batch_size, env=env) for _ in range(gradient_steps)]
        upper = rb.buffer_size if rb.full else rb.pos
        draws = [(np.random.randint(0, upper, size=batch_size), np.random.randint(0, high=rb.n_envs, size=(batch_size,)))
                 for _ in range(gradient_steps)]
        b, e = (np.concatenate(d) for d in zip(*draws, strict=True))
        rows = b * rb.n_envs + e  # the draws' rows of the buffers with their env axis flattened

        def flat(x: np.ndarray) -> np.ndarray:
            return x.reshape(rb.buffer_size * rb.n_envs, *x.shape[2:])

        def obs(x: np.ndarray) -> np.ndarray:
            gathered = env.normalize_rows(flat(x), rows) if hasattr(env, "normalize_rows") else None
            return gathered if gathered is not None else rb._normalize_obs(np.take(flat(x), rows, axis=0), env)

        data = (
            obs(rb.observations),
            np.take(flat(rb.actions), rows, axis=0),
            obs(rb.next_observations),
            (np.take(flat(rb.dones), rows) * (1 - np.take(flat(rb.timeouts), rows))).reshape(-1, 1),
            rb._normalize_reward(np.take(flat(rb.rewards), rows).reshape(-1, 1), env),
        )
        columns = [rb.to_torch(x).split(batch_size) for x in data]
        return [ReplayBufferSamples(*batch) for batch in zip(*columns, strict=True)]

    def act(self, obs: np.ndarray) -> np.ndarray:
        """SB3's `policy.predict(obs, deterministic=False)` for a Box action space: the squashed
        Gaussian's sample, unscaled to the action space, with the same noise from torch's generator.

        The actor runs in numpy on views of its parameters (so always the current ones): at a
        collection step's few rows a torch call costs more in dispatch than the arithmetic."""
        model, plan = self.model, self.actor_plan
        p = [t.detach().numpy() for t in self.actor_p]
        obs = np.asarray(obs, dtype=p[0].dtype)
        noise = th.empty((obs.shape[0], model.action_space.shape[0]), dtype=self.actor_p[0].dtype).normal_().numpy()
        if plan["per_joint"]:
            n, (joints, width) = obs.shape[0], self.joint_index.shape
            x = obs[:, self.joint_index.numpy()].reshape(n * joints, width)  # 2-D: numpy's matmul is BLAS's
            w = p[0]
            h = (x @ w[:, :width].T + p[1]).reshape(n, joints, -1) + w[:, width:].T
            h = _run_numpy(plan["trunk"][1:], p, h.reshape(n * joints, -1))
            mean = (h @ p[plan["mu"]].T + p[plan["mu"] + 1]).reshape(n, joints)
            log_std = (h @ p[plan["log_std"]].T + p[plan["log_std"] + 1]).reshape(n, joints)
        else:
            h = _run_numpy(plan["trunk"], p, obs)
            mean = h @ p[plan["mu"]].T + p[plan["mu"] + 1]
            log_std = h @ p[plan["log_std"]].T + p[plan["log_std"] + 1]
        std = np.exp(np.clip(log_std, _LOG_STD_MIN, _LOG_STD_MAX))
        actions = np.tanh(mean + noise * std).reshape((-1, *model.action_space.shape))
        return model.policy.unscale_action(actions)


def _run_numpy(plan: list[Any], params: Sequence[np.ndarray], x: np.ndarray) -> np.ndarray:
    """_run's plan in numpy."""
    for step in plan:
        if isinstance(step, tuple):
            x = x @ params[step[1]].T + params[step[1] + 1]
        elif step is F.relu:
            x = np.maximum(x, 0)
        else:
            x = np.tanh(x)
    return x
