"""The stacked (batched-matmul) MADDPG update computes exactly what a plain per-agent loop computes.

The reference below builds every agent's actor and critic input the straightforward way (concatenate the
agents' observations and actions, one matmul per layer per agent) from the same weights, and computes the
losses of equations (4)-(6) agent by agent. Losses and gradients must agree to 1e-6 (float64).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from torch.nn import functional as F

from sb3_maddpg import MADDPG
from sb3_maddpg.common.envs import MultiAgentNavigationEnv
from sb3_maddpg.maddpg.policies import MultiAgentActor, MultiAgentCritic

N_AGENTS = 3
BATCH = 32

CONFIGS = {
    "maddpg": {},
    "action_at_input": {"critic_action_layer": 0},
    "action_before_output": {"critic_action_layer": 2},
    "shared": {"share_actor": True, "share_critic": True},
    "shared_no_id": {"share_actor": True, "share_critic": True, "append_agent_id": False},
    "local_critics": {"critic_input": "local"},
    "local_shared": {"critic_input": "local", "share_critic": True},
    "matd3": {"n_critics": 2},
    "matd3_shared": {"n_critics": 2, "share_critic": True, "share_actor": True},
    "layer_norm": {"layer_norm": True},
    "layer_norm_shared_matd3": {"layer_norm": True, "n_critics": 2, "share_critic": True, "share_actor": True},
}


def make_model(policy_kwargs: dict, **kwargs: Any) -> MADDPG:
    env = MultiAgentNavigationEnv(n_agents=N_AGENTS, action_low=-2.0, action_high=1.0)
    model = MADDPG(
        "MlpPolicy",
        env,
        buffer_size=100,
        seed=1,
        gamma=0.9,
        policy_kwargs={"net_arch": {"pi": [8, 6], "qf": [10, 7]}, **policy_kwargs},
        **kwargs,
    )
    model.policy.double()
    with th.no_grad():
        # make the targets differ from the online networks, as they do after some training
        for p in [*model.policy.actor_target.parameters(), *model.policy.critic_target.parameters()]:
            p.add_(0.1 * th.randn_like(p))
        # and the LayerNorms' scales and shifts differ from 1 and 0 (and from member to member)
        for net in (model.policy.actor, model.policy.critic):
            for p in net.norms.parameters():
                p.add_(0.3 * th.randn_like(p))
    return model


def random_batch(obs_dim: int = 4, act_dim: int = 2, seed: int = 0) -> ReplayBufferSamples:
    gen = th.Generator().manual_seed(seed)
    return ReplayBufferSamples(
        observations=th.randn(BATCH, N_AGENTS, obs_dim, generator=gen, dtype=th.float64),
        actions=th.rand(BATCH, N_AGENTS * act_dim, generator=gen, dtype=th.float64) * 2 - 1,
        next_observations=th.randn(BATCH, N_AGENTS, obs_dim, generator=gen, dtype=th.float64),
        dones=(th.rand(BATCH, 1, generator=gen) < 0.3).double(),
        rewards=th.randn(BATCH, N_AGENTS, generator=gen, dtype=th.float64),
    )


class LoopReference:
    """MADDPG written agent by agent, reading the weights of a stacked policy."""

    def __init__(self, model: MADDPG) -> None:
        self.model = model
        self.policy = model.policy
        self.n, self.od, self.ad = model.n_agents, model.agent_obs_dim, model.agent_act_dim

    def actor(self, net: MultiAgentActor, agent: int, obs_i: th.Tensor) -> th.Tensor:
        return th.tanh(self.actor_preactivation(net, agent, obs_i))

    def actor_preactivation(self, net: MultiAgentActor, agent: int, obs_i: th.Tensor) -> th.Tensor:
        member = 0 if net.share_parameters else agent
        x = obs_i
        if net.id_dim:
            x = th.cat([x, F.one_hot(th.tensor(agent), self.n).to(x).expand(x.shape[0], -1)], dim=1)
        for k, layer in enumerate(net.layers):
            x = x @ layer.weight[member] + layer.bias[member, 0]
            if k < len(net.layers) - 1:
                x = th.relu(self.layer_norm(net, k, member, x))
        return x

    @staticmethod
    def layer_norm(net: MultiAgentActor | MultiAgentCritic, k: int, member: int, x: th.Tensor) -> th.Tensor:
        if not net.norms:
            return x
        norm = net.norms[k]
        mean, var = x.mean(dim=1, keepdim=True), x.var(dim=1, unbiased=False, keepdim=True)
        return (x - mean) / th.sqrt(var + 1e-5) * norm.weight[member, 0] + norm.bias[member, 0]

    def joint_action(self, net: MultiAgentActor, obs: th.Tensor) -> th.Tensor:
        return th.cat([self.actor(net, j, obs[:, j]) for j in range(self.n)], dim=1)

    def critic(self, net: MultiAgentCritic, copy_index: int, agent: int, obs: th.Tensor, joint: th.Tensor) -> th.Tensor:
        group = 0 if net.share_parameters else agent
        member = copy_index * net.n_groups + group
        if net.local:
            x, a = obs[:, agent], joint[:, agent * self.ad : (agent + 1) * self.ad]
        else:
            order = [(agent + k) % self.n for k in range(self.n)] if net.share_parameters else list(range(self.n))
            x = th.cat([obs[:, j] for j in order], dim=1)
            a = th.cat([joint[:, j * self.ad : (j + 1) * self.ad] for j in order], dim=1)
        if net.id_dim:
            x = th.cat([x, F.one_hot(th.tensor(agent), self.n).to(x).expand(x.shape[0], -1)], dim=1)
        for k, layer in enumerate(net.layers):
            if k == net.action_layer:
                inp = th.cat([x, a], dim=1)
                weight = th.cat([layer.weight[member], layer.extra_weight[member]], dim=0)
            else:
                inp, weight = x, layer.weight[member]
            x = inp @ weight + layer.bias[member, 0]
            if k != len(net.layers) - 1:
                x = th.relu(self.layer_norm(net, k, member, x))
        return x[:, 0]

    def critic_losses(self, data: ReplayBufferSamples, target_noise: th.Tensor | None) -> th.Tensor:
        pol, model = self.policy, self.model
        with th.no_grad():
            next_joint = self.joint_action(pol.actor_target, data.next_observations)
            if target_noise is not None:
                next_joint = (next_joint + target_noise).clamp(-1, 1)
        losses = []
        for i in range(self.n):
            with th.no_grad():
                next_q = (
                    th.stack(
                        [
                            self.critic(pol.critic_target, c, i, data.next_observations, next_joint)
                            for c in range(pol.critic.n_critics)
                        ]
                    )
                    .min(dim=0)
                    .values
                )
                y = data.rewards[:, i] + (1 - data.dones[:, 0]) * model.gamma * next_q
            loss_i = sum(
                ((self.critic(pol.critic, c, i, data.observations, data.actions) - y) ** 2).mean()
                for c in range(pol.critic.n_critics)
            )
            losses.append(loss_i)
        return th.stack(losses)

    def actor_losses(self, data: ReplayBufferSamples) -> th.Tensor:
        pol = self.policy
        losses = []
        for i in range(self.n):
            joint = data.actions.clone()
            joint[:, i * self.ad : (i + 1) * self.ad] = self.actor(pol.actor, i, data.observations[:, i])
            losses.append(-self.critic(pol.critic, 0, i, data.observations, joint).mean())
        return th.stack(losses)


def grads(loss: th.Tensor, params: list[th.nn.Parameter]) -> list[th.Tensor]:
    return [
        g if g is not None else th.zeros_like(p)
        for g, p in zip(th.autograd.grad(loss, params, allow_unused=True), params, strict=True)
    ]


def assert_close(a: th.Tensor, b: th.Tensor) -> None:
    np.testing.assert_allclose(a.detach().numpy(), b.detach().numpy(), rtol=0, atol=1e-6)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_critic_loss_and_gradients_match_loop(name: str) -> None:
    smoothing = {"target_policy_noise": 0.3, "target_noise_clip": 0.4} if "matd3" in name else {}
    model = make_model(CONFIGS[name], **smoothing)
    data = random_batch()
    ref = LoopReference(model)
    params = list(model.policy.critic.parameters())

    th.manual_seed(5)
    per_agent, current_q = model.critic_loss(data)
    total = per_agent.sum()
    stacked_grads = grads(total, params)
    assert current_q.shape == (model.policy.critic.n_critics, N_AGENTS, BATCH)

    noise = None
    if smoothing:
        th.manual_seed(5)
        noise = th.randn(BATCH, N_AGENTS * 2, dtype=th.float64).mul(0.3).clamp(-0.4, 0.4)
    loop = ref.critic_losses(data, noise)
    loop_grads = grads(loop.sum(), params)

    assert_close(per_agent, loop)
    assert abs(total.item() - loop.sum().item()) < 1e-6
    assert any(g.abs().sum() > 0 for g in loop_grads)
    for g_stacked, g_loop in zip(stacked_grads, loop_grads, strict=True):
        assert_close(g_stacked, g_loop)


@pytest.mark.parametrize("penalty", ["action_l2", "preactivation_l2"])
@pytest.mark.parametrize("name", ["maddpg", "shared", "local_critics", "matd3"])
def test_actor_output_penalty(name: str, penalty: str) -> None:
    """``action_l2`` adds ``action_l2 * mean(mu_i^2)`` to agent i's loss, ``preactivation_l2`` adds
    ``preactivation_l2 * mean(z_i^2)`` (``mu_i = tanh(z_i)``)."""
    model = make_model(CONFIGS[name], **{penalty: 0.5})
    data = random_batch(seed=7)
    params = list(model.policy.actor.parameters())
    per_agent = model.actor_loss(data)
    loop = LoopReference(model)
    output = loop.actor if penalty == "action_l2" else loop.actor_preactivation
    own = th.stack([output(model.policy.actor, i, data.observations[:, i]) for i in range(N_AGENTS)])
    expected = loop.actor_losses(data) + 0.5 * own.square().mean(dim=(1, 2))
    assert_close(per_agent, expected)
    for g_stacked, g_ref in zip(grads(per_agent.sum(), params), grads(expected.sum(), params), strict=True):
        assert_close(g_stacked, g_ref)
    with pytest.raises(ValueError, match=f"{penalty} must be a number >= 0.0, got -1"):
        make_model({}, **{penalty: -1})


def test_preactivation_l2_pulls_a_saturated_actor_back() -> None:
    """Deep in saturation the critic's gradient ``tanh'(z)`` has vanished; the pre-activation penalty's is left."""
    model = make_model(CONFIGS["shared"], preactivation_l2=1e-3)
    with th.no_grad():
        model.policy.actor.layers[-1].bias.fill_(20.0)  # tanh'(z) ~ 1e-17
    (bias_grad,) = grads(model.actor_loss(random_batch(seed=7)).sum(), [model.policy.actor.layers[-1].bias])
    assert (bias_grad > 1e-3).all()  # gradient descent lowers the bias, out of saturation


def test_critic_burn_in_holds_the_actors_for_its_gradient_steps(tmp_path) -> None:
    """``critic_burn_in=K``: the first K gradient steps update only the critics; from step K + 1 the actors too.
    The setting survives save and load."""
    env = MultiAgentNavigationEnv(n_agents=N_AGENTS)
    kwargs = {"net_arch": [8]}
    model = MADDPG("MlpPolicy", env, buffer_size=200, learning_starts=20, batch_size=8, critic_burn_in=6,
                   policy_kwargs=kwargs, seed=0)  # fmt: skip
    model.learn(20)  # fills the buffer, no update yet
    actor = [p.detach().clone() for p in model.policy.actor.parameters()]
    critic = [p.detach().clone() for p in model.policy.critic.parameters()]
    model.train(gradient_steps=6, batch_size=8)
    assert all(th.equal(a, p) for a, p in zip(actor, model.policy.actor.parameters(), strict=True))
    assert any(not th.equal(c, p) for c, p in zip(critic, model.policy.critic.parameters(), strict=True))
    model.train(gradient_steps=1, batch_size=8)
    assert any(not th.equal(a, p) for a, p in zip(actor, model.policy.actor.parameters(), strict=True))
    model.save(tmp_path / "m.zip")
    assert MADDPG.load(tmp_path / "m.zip").critic_burn_in == 6
    with pytest.raises(ValueError, match="critic_burn_in must be an int >= 0, got 1.5"):
        make_model({}, critic_burn_in=1.5)


def test_any_activation_trains() -> None:
    """Autograd is the only gradient path: any activation works (ELU here, SiLU through ``activate``'s fallback)."""
    env = MultiAgentNavigationEnv(n_agents=N_AGENTS)
    for activation in (th.nn.ELU, th.nn.SiLU):
        kwargs = {"net_arch": [8], "activation_fn": activation}
        model = MADDPG("MlpPolicy", env, buffer_size=100, learning_starts=20, batch_size=8, policy_kwargs=kwargs)
        before = [p.detach().clone() for p in model.policy.actor.parameters()]
        model.learn(30)
        assert all(not th.equal(b, p) for b, p in zip(before, model.policy.actor.parameters(), strict=True))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_actor_loss_and_gradients_match_loop(name: str) -> None:
    model = make_model(CONFIGS[name])
    data = random_batch(seed=1)
    params = list(model.policy.actor.parameters())
    per_agent = model.actor_loss(data)
    stacked_grads = grads(per_agent.sum(), params)
    loop = LoopReference(model).actor_losses(data)
    loop_grads = grads(loop.sum(), params)
    assert_close(per_agent, loop)
    for g_stacked, g_loop in zip(stacked_grads, loop_grads, strict=True):
        assert g_loop.abs().sum() > 0
        assert_close(g_stacked, g_loop)

    # the backward pass of train() reaches the actors only
    model.actor_loss(data).sum().backward(inputs=model._actor_params)
    assert all(p.grad is None for p in model.policy.critic.parameters())
    for p, g_loop in zip(params, loop_grads, strict=True):
        assert_close(p.grad, g_loop)


def test_each_actor_gets_only_its_own_objective() -> None:
    """Actor i's gradient comes from critic i alone (a perturbation of critic j != i changes nothing)."""
    model = make_model({})
    data = random_batch(seed=2)
    params = list(model.policy.actor.parameters())
    before = grads(model.actor_loss(data).sum(), params)
    with th.no_grad():
        for layer in model.policy.critic.layers:
            layer.weight[2].mul_(3.0)
    after = grads(model.actor_loss(data).sum(), params)
    for g0, g1 in zip(before, after, strict=True):
        assert_close(g0[:2], g1[:2])
        assert (g0[2] - g1[2]).abs().max() > 1e-6


@pytest.mark.parametrize("name", ["maddpg", "layer_norm_shared_matd3"])
def test_one_train_step_matches_loop_update(name: str) -> None:
    """A full gradient step (critic, then actor, targets every step) equals the loop update with Adam."""
    model = make_model(CONFIGS[name], tau=0.2, target_update_interval=1, learning_starts=0)
    data = random_batch(seed=3)
    reference = copy.deepcopy(model.policy)
    ref_model = copy.copy(model)
    ref_model.policy = reference
    ref = LoopReference(ref_model)

    model.replay_buffer.sample = lambda batch_size, env=None: data  # type: ignore[method-assign]
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(None, []))
    model.train(gradient_steps=1, batch_size=BATCH)

    # the same step written agent by agent
    actor_opt = th.optim.Adam(reference.actor.parameters(), lr=model.lr_schedule(1.0))
    critic_opt = th.optim.Adam(reference.critic.parameters(), lr=model.critic_lr_schedule(1.0))
    critic_opt.zero_grad()
    ref.critic_losses(data, None).sum().backward()
    critic_opt.step()
    actor_opt.zero_grad()
    ref.actor_losses(data).sum().backward()
    actor_opt.step()
    with th.no_grad():
        for online, target in [(reference.actor, reference.actor_target), (reference.critic, reference.critic_target)]:
            for p, t in zip(online.parameters(), target.parameters(), strict=True):
                t.mul_(0.8).add_(0.2 * p)

    for (name, p), (_, p_ref) in zip(model.policy.state_dict().items(), reference.state_dict().items(), strict=True):
        np.testing.assert_allclose(p.numpy(), p_ref.numpy(), atol=1e-6, err_msg=name)


def test_observation_space_must_be_per_agent_rows() -> None:
    from sb3_maddpg.common.utils import multi_agent_dims

    with pytest.raises(ValueError, match="2-D observation space"):
        multi_agent_dims(spaces.Box(-1, 1, (6,)), spaces.Box(-1, 1, (3,)))
    with pytest.raises(ValueError, match="not a positive multiple of the number of agents 3"):
        multi_agent_dims(spaces.Box(-1, 1, (3, 4)), spaces.Box(-1, 1, (4,)))
    with pytest.raises(ValueError, match="flat 1-D action space"):
        multi_agent_dims(spaces.Box(-1, 1, (3, 4)), spaces.Box(-1, 1, (3, 1)))
    with pytest.raises(ValueError, match="Box action space"):
        multi_agent_dims(spaces.Box(-1, 1, (3, 4)), spaces.Discrete(3))
    assert multi_agent_dims(spaces.Box(-1, 1, (3, 4)), spaces.Box(-1, 1, (6,))) == (3, 4, 2)


def test_matmul_precision_is_set_for_the_update_and_restored() -> None:
    env = MultiAgentNavigationEnv(n_agents=N_AGENTS)
    with pytest.raises(ValueError, match="matmul_precision must be None or one of"):
        MADDPG("MlpPolicy", env, matmul_precision="fp8", buffer_size=10)
    model = MADDPG("MlpPolicy", env, matmul_precision="bf16", buffer_size=200, learning_starts=20, seed=0)
    seen = []
    sample = model.replay_buffer.sample

    def recording_sample(batch_size: int, env: Any = None) -> ReplayBufferSamples:
        seen.append(th.backends.mkldnn.matmul.fp32_precision)
        return sample(batch_size, env=env)

    model.replay_buffer.sample = recording_sample  # type: ignore[method-assign]
    before = th.backends.mkldnn.matmul.fp32_precision
    model.learn(40)
    assert seen and set(seen) == {"bf16"}
    assert th.backends.mkldnn.matmul.fp32_precision == before
    assert all(th.isfinite(p).all() for p in model.policy.parameters())
