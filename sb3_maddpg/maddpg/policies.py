"""MADDPG policies: decentralised actors and per-agent centralised critics, stacked along an agent dimension."""

from __future__ import annotations

import io
import math
import numbers
import pathlib
from typing import Any, Literal

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.torch_layers import get_actor_critic_arch
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.common.utils import ConstantSchedule
from torch import nn

from sb3_maddpg.common.torch_layers import BatchedLayerNorm, BatchedLinear, activate
from sb3_maddpg.common.utils import multi_agent_dims

#: Version of the saved-model layout (policy state-dict keys, saved attributes). A zip written by a newer
#: layout is refused with a clear error instead of loading wrong weights.
MADDPG_FORMAT_VERSION = 1

#: Default layer sizes: the paper's critic (joint observation -> 256 -> concat joint action -> 128 -> 1) and
#: a 64-64 actor (the paper's Table 1 gives no actor sizes; 64-64 is what the benchmarks and shipped models use).
DEFAULT_NET_ARCH: dict[str, list[int]] = {"pi": [64, 64], "qf": [256, 128]}

CRITIC_INPUTS: tuple[str, ...] = ("joint", "local")

#: Arenas per matmul when acting (:meth:`MultiAgentActor.act`): a fixed shape makes each arena's action
#: independent of the number of arenas evaluated together.
ACTING_CHUNK = 64

#: ``layer_norm`` values: which networks get a LayerNorm after every hidden layer.
LAYER_NORMS: dict[bool | str, tuple[bool, bool]] = {  # value -> (actor, critic)
    False: (False, False),
    True: (True, True),
    "actor": (True, False),
    "critic": (False, True),
}


def _check_layer_sizes(name: str, sizes: Any) -> list[int]:
    if not isinstance(sizes, list | tuple) or not all(isinstance(s, int) and s > 0 for s in sizes):
        raise ValueError(f"net_arch[{name!r}] must be a list of positive ints, got {sizes!r}")
    return [int(s) for s in sizes]


def _layer_norms(n_members: int, sizes: list[int], enabled: bool) -> nn.ModuleList:
    # empty when disabled: no state-dict keys, so models saved without LayerNorm keep their layout
    return nn.ModuleList(BatchedLayerNorm(n_members, size) for size in sizes) if enabled else nn.ModuleList()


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
    :param layer_norm: a LayerNorm after every hidden layer, before its activation.
    :param output_scale: factor on the output layer's initial weights and biases (1: ``nn.Linear``'s draw; 0.1:
        near-zero initial actions, as AgileRL's ``output_vanish``).
    :param ortho_init: draw every layer orthogonally with gain ``sqrt(2)`` and zero biases (before
        ``output_scale``) instead of ``nn.Linear``'s uniform draw.
    :param linear_layers: indices (0-based) of hidden layers with no activation after them: a linear map into the
        next layer, which factors that layer's weights in two (AgileRL's encoder-head actor, obs -> 64 -> 64
        linear -> 64 -> act, is ``net_arch=[64, 64, 64]`` with ``linear_layers=(1,)``).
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
        layer_norm: bool = False,
        output_scale: float = 1.0,
        ortho_init: bool = False,
        linear_layers: tuple[int, ...] = (),
    ) -> None:
        super().__init__()
        self.n_agents = n_agents
        self.obs_dim = obs_dim
        self.act_dim = act_dim
        self.net_arch = list(net_arch)
        self.linear_layers = frozenset(linear_layers)
        self.share_parameters = share_parameters
        self.append_agent_id = append_agent_id
        self.n_members = 1 if share_parameters else n_agents
        self.id_dim = n_agents if (share_parameters and append_agent_id) else 0
        dims = [obs_dim + self.id_dim, *self.net_arch, act_dim]
        self.layers = nn.ModuleList(BatchedLinear(self.n_members, dims[k], dims[k + 1]) for k in range(len(dims) - 1))
        if ortho_init:
            for layer in self.layers:
                layer.orthogonal_(math.sqrt(2.0))
        with th.no_grad():
            self.layers[-1].weight.mul_(output_scale)
            self.layers[-1].bias.mul_(output_scale)
        self.norms = _layer_norms(self.n_members, self.net_arch, layer_norm)
        self.activation = activation_fn()
        self.register_buffer("agent_ids", th.eye(n_agents), persistent=False)

    def preactivations(self, obs: th.Tensor) -> th.Tensor:
        """All agents' outputs before the ``tanh`` that squashes them into actions (``mu = tanh(z)``).

        :param obs: ``[B, N, obs_dim]``.
        :return: ``[B, N * act_dim]`` (agent ``i``'s in columns ``i * act_dim:(i + 1) * act_dim``).
        """
        batch, n = obs.shape[0], self.n_agents
        x = obs.transpose(0, 1)
        if self.id_dim:
            x = th.cat([x, self.agent_ids[:, None, :].expand(n, batch, n)], dim=-1)
        # [N, B, .]: a shared actor's one member is broadcast over the N agents rather than run on
        # [1, N * B] rows, so that agent i's rows have the same shape as with own actors (see :meth:`act`)
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            x = layer(x)
            if k == last:
                break
            if self.norms:
                x = self.norms[k](x)
            if k not in self.linear_layers:
                x = activate(x, self.activation)
        return x.transpose(0, 1).reshape(batch, n * self.act_dim)

    def forward(self, obs: th.Tensor) -> th.Tensor:
        """All agents' actions in ``[-1, 1]``.

        :param obs: ``[B, N, obs_dim]``.
        :return: ``[B, N * act_dim]`` (agent ``i``'s action in columns ``i * act_dim:(i + 1) * act_dim``).
        """
        return self.preactivations(obs).tanh()

    def act(self, obs: th.Tensor) -> th.Tensor:
        """:meth:`forward` for acting, in pieces of :data:`ACTING_CHUNK` arenas (the last one zero-padded).
        Differentiable like :meth:`forward` (``MADDPGPolicy.forward`` runs it, as SB3's policies run their actor);
        SB3's ``predict`` calls it under ``no_grad``.

        BLAS picks its kernel, and with it the float rounding, by the shape of a matmul: without the fixed
        shape arena ``b``'s action would depend on how many arenas are evaluated beside it, and chaotic
        pursuit-evasion episodes would part ways at the 7th digit (a 50-episode evaluation would not repeat
        the first 50 of a 500-episode one). With it, every arena's action is the same whatever the batch.

        :param obs: ``[B, N, obs_dim]``.
        :return: ``[B, N * act_dim]``, as :meth:`forward`.
        """
        batch = obs.shape[0]
        padding = -batch % ACTING_CHUNK
        if padding:
            obs = th.cat([obs, obs.new_zeros(padding, *obs.shape[1:])])
        return th.cat([self(chunk) for chunk in obs.split(ACTING_CHUNK)])[:batch]

    def act_agent(self, agent_index: int, obs: th.Tensor) -> th.Tensor:
        """Agent ``agent_index``'s action in ``[-1, 1]`` from its own observation only (decentralised execution).

        It runs :meth:`act` with the other agents' observations zero (each actor reads only its own, so they do
        not change this one), which makes it the very action the joint path gives that agent, to the bit.

        :param agent_index: which agent (0-based).
        :param obs: ``[B, obs_dim]``.
        :return: ``[B, act_dim]``.
        """
        joint = obs.new_zeros(obs.shape[0], self.n_agents, obs.shape[1])
        joint[:, agent_index] = obs
        return self.act(joint)[:, agent_index * self.act_dim : (agent_index + 1) * self.act_dim]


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
    :param layer_norm: a LayerNorm after every hidden layer, before its activation.
    :param ortho_init: draw every layer orthogonally with gain ``sqrt(2)`` and zero biases instead of
        ``nn.Linear``'s uniform draw.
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
        layer_norm: bool = False,
        ortho_init: bool = False,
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
        if ortho_init:
            for layer in self.layers:
                layer.orthogonal_(math.sqrt(2.0))
        self.norms = _layer_norms(self.n_members, self.net_arch, layer_norm)
        self.activation = activation_fn()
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

    def forward(self, obs: th.Tensor, actions: th.Tensor, n_copies: int | None = None) -> th.Tensor:
        """Q-values of every agent's critic(s).

        :param obs: ``[B, N, obs_dim]``.
        :param actions: ``[B, N * act_dim]`` or ``[N, B, N * act_dim]`` (see :meth:`_action_inputs`).
        :param n_copies: evaluate only the first ``n_copies`` critic copies (default: all; 1: MATD3's ``Q_1``).
        :return: ``[n_copies, N, B]``.
        """
        copies = self.n_critics if n_copies is None else n_copies
        members = None if copies == self.n_critics else slice(0, copies * self.n_groups)
        x, a = self._obs_inputs(obs), self._action_inputs(actions)
        if copies > 1:
            x = x.repeat(copies, 1, 1) if x.dim() == 3 else x
            a = a.repeat(copies, 1, 1) if a.dim() == 3 else a
        last = len(self.layers) - 1
        for k, layer in enumerate(self.layers):
            x = layer(x, a if k == self.action_layer else None, members=members)
            if k < last:
                if self.norms:
                    x = self.norms[k](x, members=members)
                x = activate(x, self.activation)
        return x.reshape(copies, self.n_agents, -1)


def _check_finite(observation: Any) -> None:
    obs = np.asarray(observation, dtype=np.float32)
    if not np.isfinite(obs).all():
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(obs))[0])
        raise ValueError(f"observation {where} is {obs[where]}; the policy needs finite observations")


class MADDPGPolicy(BasePolicy):
    """Policy class (actors, critics and their targets) for MADDPG (Lowe et al. 2017,
    https://arxiv.org/abs/1706.02275): decentralised actors, per-agent centralised critics.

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
    :param layer_norm: A LayerNorm after every hidden layer, before its activation: ``True`` in the actors and
        the critics, ``"critic"`` or ``"actor"`` in those only, ``False`` (default) in none.
    :param actor_output_scale: Factor (> 0) on the actors' output-layer initial weights and biases: 1 (default)
        keeps ``nn.Linear``'s draw, 0.1 starts from near-zero actions as AgileRL's actors do (``output_vanish``).
    :param ortho_init: Draw every actor and critic layer orthogonally with gain ``sqrt(2)`` and zero biases, as
        AgileRL's networks are drawn, instead of ``nn.Linear``'s uniform draw (``False``, default).
    :param actor_linear_layers: Indices (0-based) of the actor's hidden layers that have no activation after them
        (default none). ``net_arch=dict(pi=[64, 64, 64], ...)`` with ``actor_linear_layers=[1]`` is AgileRL's
        actor: the functions of a 64-64 actor with the second layer's weights factored into two 64x64 matrices.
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
        layer_norm: bool | Literal["actor", "critic"] = False,
        actor_output_scale: float = 1.0,
        ortho_init: bool = False,
        actor_linear_layers: list[int] | tuple[int, ...] = (),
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
        if not isinstance(layer_norm, bool | str) or layer_norm not in LAYER_NORMS:
            raise ValueError(f"layer_norm must be one of {list(LAYER_NORMS)}, got {layer_norm!r}")
        scale_ok = isinstance(actor_output_scale, numbers.Real) and not isinstance(actor_output_scale, bool)
        if not (scale_ok and math.isfinite(actor_output_scale) and actor_output_scale > 0):
            raise ValueError(f"actor_output_scale must be a finite number > 0, got {actor_output_scale!r}")
        if not isinstance(ortho_init, bool):
            raise ValueError(f"ortho_init must be True or False, got {ortho_init!r}")
        hidden = range(len(self.actor_arch))
        if not (
            isinstance(actor_linear_layers, list | tuple)
            and all(isinstance(k, int) and not isinstance(k, bool) and k in hidden for k in actor_linear_layers)
            and len(set(actor_linear_layers)) == len(actor_linear_layers)
        ):
            raise ValueError(
                f"actor_linear_layers must be distinct indices of the actor's hidden layers {self.actor_arch} "
                f"(0..{len(self.actor_arch) - 1}), got {actor_linear_layers!r}"
            )
        self.net_arch = net_arch
        self.activation_fn = activation_fn
        self.critic_action_layer = critic_action_layer
        self.n_critics = n_critics
        self.share_actor = bool(share_actor)
        self.share_critic = bool(share_critic)
        self.append_agent_id = bool(append_agent_id)
        self.critic_input = critic_input
        self.layer_norm = layer_norm
        self.actor_output_scale = float(actor_output_scale)
        self.ortho_init = ortho_init
        self.actor_linear_layers = tuple(actor_linear_layers)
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
            layer_norm=LAYER_NORMS[self.layer_norm][0],
            output_scale=self.actor_output_scale,
            ortho_init=self.ortho_init,
            linear_layers=self.actor_linear_layers,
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
            layer_norm=LAYER_NORMS[self.layer_norm][1],
            ortho_init=self.ortho_init,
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
                layer_norm=self.layer_norm,
                actor_output_scale=self.actor_output_scale,
                ortho_init=self.ortho_init,
                actor_linear_layers=self.actor_linear_layers,
                lr_schedule=self._dummy_schedule,  # dummy lr schedule, not needed for loading policy alone
                optimizer_class=self.optimizer_class,
                optimizer_kwargs=self.optimizer_kwargs,
            )
        )
        return data

    def forward(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(observation, deterministic=deterministic)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict``, refusing a NaN or infinite observation (an actor would turn it into NaN commands,
        which a robot or the simulator would take as a turn)."""
        _check_finite(observation)
        return super().predict(observation, state=state, episode_start=episode_start, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        # The actors are deterministic: ``deterministic`` is ignored (exploration noise is added by the algorithm).
        assert isinstance(observation, th.Tensor)
        return self.actor.act(observation.to(self.actor.layers[0].weight.dtype))

    def agent_action(self, agent_index: int, observation: np.ndarray) -> np.ndarray:
        """Agent ``agent_index``'s action from that agent's own observation only (decentralised execution).

        Computed by :meth:`MultiAgentActor.act_agent`: the joint acting path with the other agents' observations
        zero, so that it is the very action the joint path gives that agent (each actor reads only its own row).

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
        _check_finite(obs)
        single = obs.ndim == 1
        self.set_training_mode(False)
        with th.no_grad():
            obs_tensor = th.as_tensor(obs.reshape(-1, self.obs_dim), device=self.device)
            scaled = self.actor.act_agent(int(agent_index), obs_tensor.to(self.actor.layers[0].weight.dtype))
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
