"""MADDPG policies: decentralised actors and per-agent centralised critics, stacked along an agent dimension."""

from __future__ import annotations

import io
import pathlib
from typing import Any, Literal, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.torch_layers import get_actor_critic_arch
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.common.utils import ConstantSchedule
from torch import nn

from sb3_maddpg.common.torch_layers import (
    EXPLICIT_ACTIVATIONS,
    BatchedLinear,
    activate,
    activation_backward,
    input_gradient,
    stack_gradients,
)
from sb3_maddpg.common.utils import multi_agent_dims

#: Version of the saved-model layout (policy state-dict keys, saved attributes). A zip written by a newer
#: layout is refused with a clear error instead of loading wrong weights.
MADDPG_FORMAT_VERSION = 1

#: Default layer sizes: the paper's critic (joint observation -> 256 -> concat joint action -> 128 -> 1) and
#: a 64-64 actor (the paper gives no actor sizes; 64-64 is the DESIGN.md benchmark architecture).
DEFAULT_NET_ARCH: dict[str, list[int]] = {"pi": [64, 64], "qf": [256, 128]}

CRITIC_INPUTS: tuple[str, ...] = ("joint", "local")


def _check_layer_sizes(name: str, sizes: Any) -> list[int]:
    if not isinstance(sizes, list | tuple) or not all(isinstance(s, int) and s > 0 for s in sizes):
        raise ValueError(f"net_arch[{name!r}] must be a list of positive ints, got {sizes!r}")
    return [int(s) for s in sizes]


class MultiAgentActor(nn.Module):
    """Deterministic decentralised actors ``mu_i(o_i)``, one per agent, evaluated with batched matmuls.

    :param n_agents: number of agents ``N``.
    :param obs_dim: size of one agent's observation.
    :param act_dim: size of one agent's action.
    :param net_arch: hidden layer sizes.
    :param activation_fn: activation between hidden layers (the output is squashed with ``tanh``).
    :param share_parameters: one actor for all agents (homogeneous agents) instead of one per agent.
    :param append_agent_id: with ``share_parameters``, append a one-hot agent index to the observation;
        without it the shared actor is fully symmetric and can drive any number of agents.
    """

    def __init__(
        self,
        n_agents: int,
        obs_dim: int,
        act_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module] = nn.ReLU,
        share_parameters: bool = False,
        append_agent_id: bool = True,
    ) -> None:
        super().__init__()
        self.n_agents = n_agents
        self.obs_dim = obs_dim
        self.act_dim = act_dim
        self.net_arch = list(net_arch)
        self.share_parameters = share_parameters
        self.append_agent_id = append_agent_id
        self.n_members = 1 if share_parameters else n_agents
        self.id_dim = n_agents if (share_parameters and append_agent_id) else 0
        dims = [obs_dim + self.id_dim, *self.net_arch, act_dim]
        self.layers = nn.ModuleList(BatchedLinear(self.n_members, dims[k], dims[k + 1]) for k in range(len(dims) - 1))
        self.activation = activation_fn()
        self.register_buffer("agent_ids", th.eye(n_agents), persistent=False)

    def forward(self, obs: th.Tensor) -> th.Tensor:
        """All agents' actions in ``[-1, 1]``.

        :param obs: ``[B, N, obs_dim]``.
        :return: ``[B, N * act_dim]`` (agent ``i``'s action in columns ``i * act_dim:(i + 1) * act_dim``).
        """
        batch, n = obs.shape[0], self.n_agents
        actions, _ = self.forward_cached(obs)
        return actions.reshape(n, batch, self.act_dim).transpose(0, 1).reshape(batch, n * self.act_dim)

    @property
    def supports_explicit_gradients(self) -> bool:
        """Whether :meth:`parameter_gradients` knows the backward pass of this actor's activation."""
        return type(self.activation) in EXPLICIT_ACTIVATIONS

    def forward_cached(self, obs: th.Tensor) -> tuple[th.Tensor, list[th.Tensor]]:
        """All agents' actions in the networks' own layout, keeping every layer's input (for
        :meth:`parameter_gradients`, under ``no_grad``; :meth:`forward` reshapes the actions).

        :param obs: ``[B, N, obs_dim]``.
        :return: actions ``[M, B', act_dim]`` (``M = N, B' = B`` per agent, or ``M = 1, B' = N * B`` for a shared
            actor; agent-major either way, so a reshape to ``[N, B, act_dim]`` is agent by agent) and the
            layers' inputs for :meth:`parameter_gradients`.
        """
        batch = obs.shape[0]
        n = self.n_agents
        x = obs.transpose(0, 1)
        if self.id_dim:
            x = th.cat([x, self.agent_ids[:, None, :].expand(n, batch, n)], dim=-1)
        if self.share_parameters:
            x = x.reshape(1, n * batch, x.shape[-1])
        inputs: list[th.Tensor] = []
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            inputs.append(x)
            x = layer(x)
            x = x.tanh_() if k == last else activate(x, self.activation)
        return x, inputs

    def parameter_gradients(
        self, inputs: list[th.Tensor], actions: th.Tensor, grad_actions: th.Tensor
    ) -> list[th.Tensor]:
        """Gradients of a loss with respect to every actor parameter, by the chain rule written out.

        :param inputs: the layers' inputs from :meth:`forward_cached`.
        :param actions: the actions from :meth:`forward_cached` (the ``tanh`` outputs).
        :param grad_actions: gradient of the loss with respect to them, same layout (``[N, B, act_dim]`` also
            accepted: it is reshaped).
        :return: one gradient per parameter, in the order of ``self.parameters()``.
        """
        if not self.supports_explicit_gradients:
            raise ValueError(
                f"explicit gradients support the activations {EXPLICIT_ACTIVATIONS}, this actor uses "
                f"{self.activation!r}: use gradients='autograd'"
            )
        grad = th.ops.aten.tanh_backward(grad_actions.reshape(actions.shape), actions)
        return stack_gradients(list(self.layers), inputs, grad, self.activation)

    def forward_agent(self, agent_index: int, obs: th.Tensor) -> th.Tensor:
        """Agent ``agent_index``'s action in ``[-1, 1]`` from its own observation only.

        :param agent_index: which agent (0-based).
        :param obs: ``[B, obs_dim]``.
        :return: ``[B, act_dim]``.
        """
        member = 0 if self.share_parameters else agent_index
        x = obs
        if self.id_dim:
            x = th.cat([x, self.agent_ids[agent_index].expand(obs.shape[0], self.n_agents)], dim=-1)
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            x = layer.member_forward(member, x)
            x = x.tanh_() if k == last else activate(x, self.activation)
        return x


class CriticForwardCache(NamedTuple):
    """What :meth:`MultiAgentCritic.forward_cached` keeps for :meth:`MultiAgentCritic.parameter_gradients`.

    :param inputs: the input of every layer (layer ``k > 0``: the activation output of layer ``k - 1``).
    :param actions: the action input of the action layer.
    :param base: the action layer's pre-activation without the action term (what
        :meth:`MultiAgentCritic.action_layer_base` returns for these observations).
    """

    inputs: list[th.Tensor]
    actions: th.Tensor
    base: th.Tensor


class MultiAgentCritic(nn.Module):
    """Per-agent critics ``Q_i(o_1..o_N, a_1..a_N)`` (eq. 4-6 of the paper), all evaluated with batched matmuls.

    Layer ``k`` of ``net_arch`` takes the (joint) observation features; the (joint) action enters at the
    input of layer ``action_layer`` (0: concatenated with the observation like SB3's ``ContinuousCritic``;
    1: the paper's critic, observation -> 256 -> concat action -> 128 -> 1).

    With ``share_parameters`` one critic serves every agent: agent ``i`` sees the joint observation and
    action rolled so that its own come first (ego-centric order), plus a one-hot index if
    ``append_agent_id``. ``local=True`` gives independent critics ``Q_i(o_i, a_i)`` (independent DDPG, the
    ablation that shows what the central critic buys).

    :param n_agents: number of agents ``N``.
    :param obs_dim: size of one agent's observation.
    :param act_dim: size of one agent's action.
    :param net_arch: hidden layer sizes.
    :param activation_fn: activation between layers.
    :param n_critics: critic copies per agent (2 for MATD3's clipped double Q).
    :param action_layer: index of the layer whose input gets the action (``0 <= action_layer <= len(net_arch)``).
    :param share_parameters: one critic for all agents.
    :param append_agent_id: with ``share_parameters``, append a one-hot agent index to the input.
    :param local: independent critics on the agent's own observation and action only.
    """

    def __init__(
        self,
        n_agents: int,
        obs_dim: int,
        act_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module] = nn.ReLU,
        n_critics: int = 1,
        action_layer: int = 1,
        share_parameters: bool = False,
        append_agent_id: bool = True,
        local: bool = False,
    ) -> None:
        super().__init__()
        if not isinstance(n_critics, int) or n_critics < 1:
            raise ValueError(f"n_critics must be an int >= 1, got {n_critics!r}")
        if not isinstance(action_layer, int) or not 0 <= action_layer <= len(net_arch):
            raise ValueError(
                f"critic_action_layer must be an int in [0, {len(net_arch)}] (the critic has {len(net_arch)} "
                f"hidden layers {net_arch}), got {action_layer!r}"
            )
        self.n_agents = n_agents
        self.obs_dim = obs_dim
        self.act_dim = act_dim
        self.net_arch = list(net_arch)
        self.n_critics = n_critics
        self.action_layer = action_layer
        self.share_parameters = share_parameters
        self.append_agent_id = append_agent_id
        self.local = local
        self.n_groups = 1 if share_parameters else n_agents
        self.n_members = n_critics * self.n_groups
        self.id_dim = n_agents if (share_parameters and append_agent_id) else 0
        self.obs_in = (obs_dim if local else n_agents * obs_dim) + self.id_dim
        self.act_in = act_dim if local else n_agents * act_dim
        dims = [self.obs_in, *self.net_arch, 1]
        self.layers = nn.ModuleList(
            BatchedLinear(self.n_members, dims[k], dims[k + 1], self.act_in if k == action_layer else 0)
            for k in range(len(dims) - 1)
        )
        self.activation = activation_fn()
        # plain tuples (slicing an nn.ModuleList builds a new module at every call)
        self._layers_before_action = tuple(self.layers[:action_layer])
        self._layers_after_action = tuple(self.layers[action_layer + 1 :])
        roll = (th.arange(n_agents)[:, None] + th.arange(n_agents)[None, :]) % n_agents
        self.register_buffer("roll_index", roll, persistent=False)
        self.register_buffer("agent_ids", th.eye(n_agents), persistent=False)

    def _obs_inputs(self, obs: th.Tensor) -> th.Tensor:
        """Per-group observation input: ``[G, B', obs_in]``, or ``[B, obs_in]`` when shared by all members.

        ``G`` is 1 for a shared critic (then ``B' = N * B``, agent-major) and ``N`` otherwise.

        :param obs: ``[B, N, obs_dim]``.
        """
        batch = obs.shape[0]
        n = self.n_agents
        if self.local:
            x_obs = obs.transpose(0, 1)
        elif self.share_parameters:
            # ego-centric order: agent i's critic sees agents i, i+1, ... (mod N)
            x_obs = obs[:, self.roll_index].transpose(0, 1).reshape(n, batch, n * self.obs_dim)
        else:
            return obs.reshape(batch, n * self.obs_dim)
        if self.id_dim:
            x_obs = th.cat([x_obs, self.agent_ids[:, None, :].expand(n, batch, n)], dim=-1)
        if self.share_parameters:
            x_obs = x_obs.reshape(1, n * batch, x_obs.shape[-1])
        return x_obs

    def _action_inputs(self, actions: th.Tensor) -> th.Tensor:
        """Per-group action input: ``[G, B', act_in]``, or ``[B, act_in]`` when shared by all members.

        :param actions: ``[B, N * act_dim]`` (the same joint action for every agent's critic) or
            ``[N, B, N * act_dim]`` (row ``i``: the joint action that agent ``i``'s critic evaluates).
        """
        n, ad = self.n_agents, self.act_dim
        per_agent = actions.dim() == 3
        batch = actions.shape[1] if per_agent else actions.shape[0]
        if self.local:
            if per_agent:
                # agent i's critic sees only its own slice of row i
                x_act = th.diagonal(actions.reshape(n, batch, n, ad), dim1=0, dim2=2).permute(2, 0, 1)
            else:
                x_act = actions.reshape(batch, n, ad).transpose(0, 1)
        elif self.share_parameters:
            if per_agent:
                index = self.roll_index[:, None, :, None].expand(n, batch, n, ad)
                x_act = th.gather(actions.reshape(n, batch, n, ad), 2, index).reshape(n, batch, n * ad)
            else:
                x_act = actions.reshape(batch, n, ad)[:, self.roll_index].transpose(0, 1).reshape(n, batch, n * ad)
        else:
            return actions
        if self.share_parameters:
            x_act = x_act.reshape(1, n * batch, x_act.shape[-1])
        return x_act

    def _members(self, copies: int) -> slice | None:
        return None if copies == self.n_critics else slice(0, copies * self.n_groups)

    def action_layer_base(self, obs: th.Tensor, n_copies: int | None = None) -> th.Tensor:
        """Everything the critics compute before the action enters: the action layer's pre-activation
        without its action term, ``[n_copies * G, B', out]`` (member-major).

        :param obs: ``[B, N, obs_dim]``.
        :param n_copies: evaluate only the first ``n_copies`` critic copies (default: all).
        """
        copies = self.n_critics if n_copies is None else n_copies
        members = self._members(copies)
        x = self._obs_inputs(obs)
        if copies > 1 and x.dim() == 3:
            x = x.repeat(copies, 1, 1)
        for layer in self._layers_before_action:
            x = activate(layer(x, members=members), self.activation)
        return self.layers[self.action_layer].forward_main(x, members=members)

    def forward_from_base(
        self, base: th.Tensor, actions: th.Tensor, n_copies: int | None = None, detach: bool = False
    ) -> th.Tensor:
        """Finish the critics from :meth:`action_layer_base`'s output.

        :param base: ``[n_copies * G, B', out]`` from :meth:`action_layer_base`.
        :param actions: ``[B, N * act_dim]`` or ``[N, B, N * act_dim]`` (see :meth:`_action_inputs`).
        :param n_copies: number of critic copies in ``base`` (default: all).
        :param detach: use the critics' parameters detached from autograd, so that a loss on the result
            sends gradients only to the actions (the actor update).
        :return: Q-values ``[n_copies, N, B]``.
        """
        copies = self.n_critics if n_copies is None else n_copies
        members = self._members(copies)
        a = self._action_inputs(actions)
        if copies > 1 and a.dim() == 3:
            a = a.repeat(copies, 1, 1)
        x = self.layers[self.action_layer].add_extra(base, a, members=members, detach=detach)
        for layer in self._layers_after_action:
            x = layer(activate(x, self.activation), members=members, detach=detach)
        return x.reshape(copies, self.n_agents, -1)

    @property
    def supports_explicit_gradients(self) -> bool:
        """Whether :meth:`parameter_gradients` knows the backward pass of this critic's activation."""
        return type(self.activation) in EXPLICIT_ACTIVATIONS

    def forward_cached(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, CriticForwardCache]:
        """All critic copies' Q-values, keeping what :meth:`parameter_gradients` needs (call under ``no_grad``).

        :param obs: ``[B, N, obs_dim]``.
        :param actions: the joint action ``[B, N * act_dim]`` every agent's critic evaluates.
        :return: Q-values ``[n_critics, N, B]`` and the cache.
        """
        copies = self.n_critics
        x = self._obs_inputs(obs)
        if copies > 1 and x.dim() == 3:
            x = x.repeat(copies, 1, 1)
        a = self._action_inputs(actions)
        if copies > 1 and a.dim() == 3:
            a = a.repeat(copies, 1, 1)
        inputs: list[th.Tensor] = []
        base = x
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            inputs.append(x)
            z = layer.forward_main(x)
            if k == self.action_layer:
                base = z
                z = layer.add_extra(z, a)  # a new tensor: ``base`` stays what it is
            x = z if k == last else activate(z, self.activation)
        return x.reshape(copies, self.n_agents, -1), CriticForwardCache(inputs, a, base)

    def parameter_gradients(self, cache: CriticForwardCache, grad_q: th.Tensor) -> list[th.Tensor]:
        """Gradients of a loss with respect to every critic parameter, by the chain rule written out.

        Equal to what autograd computes for the same forward pass (tested), without its graph bookkeeping
        (worth ~7-9% of an update here, docs/benchmarks.md).

        :param cache: from :meth:`forward_cached`.
        :param grad_q: gradient of the loss with respect to the Q-values, ``[n_critics, N, B]``.
        :return: one gradient per parameter, in the order of ``self.parameters()``.
        """
        if not self.supports_explicit_gradients:
            raise ValueError(
                f"explicit gradients support the activations {EXPLICIT_ACTIVATIONS}, this critic uses "
                f"{self.activation!r}: use gradients='autograd'"
            )
        grad = grad_q.reshape(self.n_members, -1, 1)
        return stack_gradients(list(self.layers), cache.inputs, grad, self.activation, extra_input=cache.actions)

    def own_action_weight(self) -> th.Tensor:
        """Rows of the first critic copy's action weight that multiply each agent's *own* action,
        ``[G, act_dim, out]`` (per agent: its block of the joint action; shared ego-centric or local critics: the
        first ``act_dim`` rows)."""
        weight = self.layers[self.action_layer].extra_weight
        assert weight is not None
        weight = weight[: self.n_groups]
        ad = self.act_dim
        if self.local or self.share_parameters:
            return weight[:, :ad]
        n = self.n_agents
        agents = th.arange(n, device=weight.device)
        return weight.reshape(n, n, ad, weight.shape[-1])[agents, agents]

    def actor_objective(
        self, base: th.Tensor, buffer_actions: th.Tensor, own_actions: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor]:
        """The actors' objective of equation (6) and its gradient with respect to the actors' actions, explicitly.

        Agent ``i``'s first critic evaluates the buffer's joint action with its own action replaced by
        ``mu_i(o_i)``. The action enters one layer linearly, so the replacement is a correction of that layer's
        pre-activation by ``(mu_i - a_i) @ W_own_i`` (:meth:`own_action_weight`) on top of the buffer action's
        term: no joint action tensor per agent is built. Call under ``no_grad``.

        :param base: the first copy's :meth:`action_layer_base`, ``[G, B', out]``.
        :param buffer_actions: the replay buffer's joint actions ``[B, N * act_dim]``.
        :param own_actions: the actors' actions, agent-major (``[N, B, act_dim]`` or any reshape of it).
        :return: ``Q_i`` ``[N, B]`` and the gradient of ``-sum_i mean_b Q_i`` with respect to ``own_actions``,
            ``[G, B', act_dim]`` (agent-major, like ``own_actions``).
        """
        n, ad = self.n_agents, self.act_dim
        batch = buffer_actions.shape[0]
        members = self._members(1)
        layer = self.layers[self.action_layer]
        w_own = self.own_action_weight()
        z = layer.add_extra(base, self._action_inputs(buffer_actions), members=members)
        own_buffer = buffer_actions.reshape(batch, n, ad).transpose(0, 1).reshape(self.n_groups, -1, ad)
        z = th.baddbmm(z, own_actions.reshape(own_buffer.shape) - own_buffer, w_own)
        last = len(self.layers) - 1
        activations: list[th.Tensor] = []
        x = z
        for k in range(self.action_layer, last + 1):
            if k > self.action_layer:
                x = self.layers[k].forward_main(x, members=members)
            if k < last:
                x = activate(x, self.activation)
                activations.append(x)
        q = x
        grad = th.full_like(q, -1.0 / batch)  # d(-mean_b Q)/dQ
        for k in range(last, self.action_layer, -1):
            grad = input_gradient(self.layers[k].weight[: self.n_groups], grad)
            grad = activation_backward(grad, activations[k - self.action_layer - 1], self.activation)
        return q.reshape(n, batch), th.bmm(grad, w_own.transpose(1, 2))

    def forward(self, obs: th.Tensor, actions: th.Tensor, n_copies: int | None = None) -> th.Tensor:
        """Q-values of every agent's critic(s).

        :param obs: ``[B, N, obs_dim]``.
        :param actions: ``[B, N * act_dim]`` or ``[N, B, N * act_dim]`` (see :meth:`_action_inputs`).
        :param n_copies: evaluate only the first ``n_copies`` critic copies (default: all).
        :return: ``[n_copies, N, B]``.
        """
        return self.forward_from_base(self.action_layer_base(obs, n_copies), actions, n_copies)


class MADDPGPolicy(BasePolicy):
    """Policy class (actors, critics and their targets) for MADDPG.

    Observation ``Box(N, obs_dim)``, flat action ``Box(N * act_dim,)``. Actor ``i`` maps agent ``i``'s
    observation to its action (squashed with ``tanh`` to ``[-1, 1]``, unscaled to the action bounds by
    :meth:`predict` / :meth:`agent_action`); critic ``i`` maps the joint observation and joint action to agent
    ``i``'s Q-value. All agents' networks are stacked along an agent dimension (batched matmuls).

    :param observation_space: Observation space, ``Box(N, obs_dim)``.
    :param action_space: Action space, ``Box(N * act_dim,)`` with finite bounds.
    :param lr_schedule: Learning rate schedule used to create the optimizers (the algorithm sets the actor and
        critic learning rates at every update).
    :param net_arch: Hidden layer sizes: a list (same for actor and critic) or ``dict(pi=[...], qf=[...])``.
        Default ``dict(pi=[64, 64], qf=[256, 128])``.
    :param activation_fn: Activation function of the hidden layers.
    :param critic_action_layer: Index of the critic layer whose input receives the joint action: 1 (default)
        is the paper's critic (observation -> 256 -> concat action -> 128 -> 1), 0 concatenates the action
        with the observation at the input (SB3 ``ContinuousCritic``).
    :param n_critics: Critic copies per agent: 1 for MADDPG, 2 for MATD3 (clipped double Q).
    :param share_actor: One actor shared by all agents (homogeneous agents).
    :param share_critic: One critic shared by all agents (each agent sees the joint input in ego-centric
        order: its own observation and action first).
    :param append_agent_id: With a shared actor or critic, append a one-hot agent index to its input.
    :param critic_input: ``"joint"`` (centralised critics, MADDPG) or ``"local"`` (each critic sees only its
        agent's observation and action: independent DDPG, for ablations).
    :param optimizer_class: The optimizer to use, ``th.optim.Adam`` by default.
    :param optimizer_kwargs: Additional keyword arguments, excluding the learning rate, to pass to the
        optimizer. Default for Adam/AdamW: ``{"fused": True}`` (one fused kernel per step on CPU and CUDA).
    :param normalize_images: Unused (observations are vectors); kept for SB3 compatibility.
    """

    actor: MultiAgentActor
    actor_target: MultiAgentActor
    critic: MultiAgentCritic
    critic_target: MultiAgentCritic

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        critic_action_layer: int = 1,
        n_critics: int = 1,
        share_actor: bool = False,
        share_critic: bool = False,
        append_agent_id: bool = True,
        critic_input: Literal["joint", "local"] = "joint",
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = False,
    ) -> None:
        self.n_agents, self.obs_dim, self.act_dim = multi_agent_dims(observation_space, action_space)
        if optimizer_kwargs is None:
            optimizer_kwargs = {"fused": True} if optimizer_class in (th.optim.Adam, th.optim.AdamW) else {}
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            squash_output=True,
            normalize_images=normalize_images,
        )
        if net_arch is None:
            net_arch = {key: list(value) for key, value in DEFAULT_NET_ARCH.items()}
        if not isinstance(net_arch, list | dict):
            raise ValueError(f"net_arch must be a list of ints or dict(pi=[...], qf=[...]), got {net_arch!r}")
        if isinstance(net_arch, dict) and set(net_arch) != {"pi", "qf"}:
            raise ValueError(f"net_arch dict must have exactly the keys 'pi' and 'qf', got {sorted(net_arch)}")
        actor_arch, critic_arch = get_actor_critic_arch(net_arch)
        self.actor_arch = _check_layer_sizes("pi", actor_arch)
        self.critic_arch = _check_layer_sizes("qf", critic_arch)
        if critic_input not in CRITIC_INPUTS:
            raise ValueError(f"critic_input must be one of {CRITIC_INPUTS}, got {critic_input!r}")
        self.net_arch = net_arch
        self.activation_fn = activation_fn
        self.critic_action_layer = critic_action_layer
        self.n_critics = n_critics
        self.share_actor = bool(share_actor)
        self.share_critic = bool(share_critic)
        self.append_agent_id = bool(append_agent_id)
        self.critic_input = critic_input
        self._build(lr_schedule)

    def make_actor(self) -> MultiAgentActor:
        """A new set of actors with this policy's configuration."""
        return MultiAgentActor(
            self.n_agents,
            self.obs_dim,
            self.act_dim,
            self.actor_arch,
            self.activation_fn,
            share_parameters=self.share_actor,
            append_agent_id=self.append_agent_id,
        )

    def make_critic(self) -> MultiAgentCritic:
        """A new set of critics with this policy's configuration."""
        return MultiAgentCritic(
            self.n_agents,
            self.obs_dim,
            self.act_dim,
            self.critic_arch,
            self.activation_fn,
            n_critics=self.n_critics,
            action_layer=self.critic_action_layer,
            share_parameters=self.share_critic,
            append_agent_id=self.append_agent_id,
            local=self.critic_input == "local",
        )

    def _build(self, lr_schedule: Schedule) -> None:
        self.actor = self.make_actor()
        self.actor_target = self.make_actor()
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic = self.make_critic()
        self.critic_target = self.make_critic()
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor.optimizer = self.optimizer_class(  # type: ignore[assignment]
            self.actor.parameters(),
            lr=lr_schedule(1),  # type: ignore[call-arg]
            **self.optimizer_kwargs,
        )
        self.critic.optimizer = self.optimizer_class(  # type: ignore[assignment]
            self.critic.parameters(),
            lr=lr_schedule(1),  # type: ignore[call-arg]
            **self.optimizer_kwargs,
        )
        # what set_training_mode switches (the targets stay in evaluation mode)
        self._mode_modules = (*self.actor.modules(), *self.critic.modules())
        # Target networks are never trained directly
        self.actor_target.train(False)
        self.critic_target.train(False)
        for param in [*self.actor_target.parameters(), *self.critic_target.parameters()]:
            param.requires_grad_(False)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            dict(
                net_arch=self.net_arch,
                activation_fn=self.activation_fn,
                critic_action_layer=self.critic_action_layer,
                n_critics=self.n_critics,
                share_actor=self.share_actor,
                share_critic=self.share_critic,
                append_agent_id=self.append_agent_id,
                critic_input=self.critic_input,
                lr_schedule=self._dummy_schedule,  # dummy lr schedule, not needed for loading policy alone
                optimizer_class=self.optimizer_class,
                optimizer_kwargs=self.optimizer_kwargs,
            )
        )
        return data

    def forward(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(observation, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        # The actors are deterministic: ``deterministic`` is ignored (exploration noise is added by the algorithm).
        assert isinstance(observation, th.Tensor)
        return self.actor(observation.to(self.actor.layers[0].weight.dtype))

    def agent_action(self, agent_index: int, observation: np.ndarray) -> np.ndarray:
        """Run actor ``agent_index`` alone on that agent's own observation (decentralised execution).

        :param agent_index: which agent/robot (0-based, ``< n_agents``).
        :param observation: that agent's observation, shape ``[obs_dim]`` or ``[batch, obs_dim]``.
        :return: its action(s) in the environment's units (unscaled with that agent's slice of the action
            bounds), shape ``[act_dim]`` or ``[batch, act_dim]``.
        """
        if isinstance(agent_index, bool) or not isinstance(agent_index, int | np.integer):
            raise ValueError(f"agent_index must be an int in [0, {self.n_agents}), got {agent_index!r}")
        if not 0 <= agent_index < self.n_agents:
            raise ValueError(f"agent_index must be in [0, {self.n_agents}), got {agent_index}")
        obs = np.asarray(observation, dtype=np.float32)
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_dim:
            raise ValueError(
                f"agent observation must have shape ({self.obs_dim},) or (batch, {self.obs_dim}), got {obs.shape}"
            )
        single = obs.ndim == 1
        self.set_training_mode(False)
        with th.no_grad():
            obs_tensor = th.as_tensor(obs.reshape(-1, self.obs_dim), device=self.device)
            scaled = self.actor.forward_agent(int(agent_index), obs_tensor.to(self.actor.layers[0].weight.dtype))
        scaled_np = scaled.cpu().numpy()
        assert isinstance(self.action_space, spaces.Box)
        lo = self.action_space.low.reshape(self.n_agents, self.act_dim)[agent_index]
        hi = self.action_space.high.reshape(self.n_agents, self.act_dim)[agent_index]
        action = (lo + 0.5 * (scaled_np + 1.0) * (hi - lo)).astype(self.action_space.dtype)
        return action[0] if single else action

    def set_training_mode(self, mode: bool) -> None:
        """
        Put the policy in either training or evaluation mode.

        :param mode: if true, set to training mode, else set to evaluation mode
        """
        # called at every env step and every update: a flat loop instead of nn.Module.train's recursion,
        # setting the plain bool attribute directly (nn.Module.__setattr__ costs ~8 us a call)
        for module in self._mode_modules:
            object.__setattr__(module, "training", mode)
        object.__setattr__(self, "training", mode)


MlpPolicy = MADDPGPolicy


def load_policy(path: str | pathlib.Path | io.BufferedIOBase, device: th.device | str = "cpu") -> MADDPGPolicy:
    """Rebuild only the policy (actors and critics) of a saved MADDPG model, without a replay buffer.

    This is the deployment path: a robot controller needs the actors, not the 1M-row replay buffer that
    ``MADDPG.load`` would allocate.

    :param path: the ``.zip`` written by ``MADDPG.save`` (path or file-like object).
    :param device: device to put the networks on.
    :return: the policy in evaluation mode; use :meth:`MADDPGPolicy.predict` for all agents or
        :meth:`MADDPGPolicy.agent_action` for one robot.
    :raises ValueError: if the zip is not a MADDPG model or was written by a newer format.
    """
    data, params, _ = load_from_zip_file(path, device=device, load_data=True)
    if data is None or "policy_class" not in data:
        raise ValueError(f"{path!r} holds no SB3 model data (no 'policy_class' in its 'data')")
    policy_class = data["policy_class"]
    if not (isinstance(policy_class, type) and issubclass(policy_class, MADDPGPolicy)):
        raise ValueError(f"{path!r} is not a MADDPG model: its policy class is {policy_class!r}")
    version = data.get("maddpg_format_version", MADDPG_FORMAT_VERSION)
    if version > MADDPG_FORMAT_VERSION:
        raise ValueError(
            f"{path!r} was saved with MADDPG format version {version}; this sb3_maddpg reads up to "
            f"{MADDPG_FORMAT_VERSION}: upgrade sb3_maddpg"
        )
    policy_kwargs = dict(data.get("policy_kwargs", {}))
    policy_kwargs.pop("device", None)
    policy = policy_class(data["observation_space"], data["action_space"], ConstantSchedule(0.0), **policy_kwargs)
    policy.load_state_dict(params["policy"])
    policy = policy.to(device)
    policy.set_training_mode(False)
    return policy
