"""Peer benchmark: sb3-maddpg vs the MADDPG implementations a user would pick instead (TorchRL, AgileRL, BenchMARL),
on one scenario, in one run.

Scenario for all: ``PursuitEvasionParallelEnv`` (PettingZoo parallel API; sb3-maddpg drives the same simulator
core through ``PursuitEvasionVecEnv``), condition 1, the standard solution's reward and observation, the training
evader at 50% of its turn rate. Settings for all (``zoo_configs/quick.yml``, the run that captures in ~12k
steps): actor 64-64 (ReLU, tanh output), critic joint observation -> 256 -> concat joint action -> 128 -> 1
(``critic_action_layer=1``), batch 256, a 100,000-transition buffer, actor lr 1e-4, critic lr 3e-4, gamma 0.99,
targets updated every update with tau 0.005, Table 1's OU noise (x <- 0.85 x + N(0, 0.2^2) per step, restarted
at every episode), ``learning_starts`` uniform random steps first, then 1 gradient update per env step, one torch
thread. "n envs": the peer's own batching of n copies of the env (sb3-maddpg: ``PursuitEvasionVecEnv`` with n
arenas and ``gradient_steps=n``; TorchRL and BenchMARL: ``SerialEnv``; AgileRL: ``AsyncPettingZooVecEnv``, its only
batching, n worker processes), still 1 update per env step.

For each implementation it prints env-steps/s over the timed part of training (every step with its update),
updates/s alone (the update on the filled buffer, no env) and the capture rate of ``--episodes`` evaluation
episodes with the project's protocol (:func:`sb3_maddpg.application.evaluation.evaluate_policy_on_condition`:
condition 1, full-strength evader, deterministic actions, seed 0) run on each implementation's trained actors,
median over the seeds; ratios are against sb3-maddpg with the same number of envs, measured in the same run.
Runs are interleaved seed by seed (sb3-maddpg, then each peer importable here, then the next seed) so that load
from other processes hits them alike.

    python benchmarks/bench_peers.py --quick                     # CI-sized: a few hundred steps, 1 seed
    python benchmarks/bench_peers.py --markdown                  # the full run (docs/benchmarks.md)

TorchRL is the ``peers`` extra (``pip install -c constraints.txt -e ".[peers]"``). AgileRL and BenchMARL cannot be
installed beside the project's pins: each runs in a venv of its own, with the project installed there too
(``benchmarks/constraints-agilerl.txt``, ``benchmarks/constraints-benchmarl.txt``, :data:`OWN_VENV`;
docs/benchmarks.md has the commands). Each run takes the implementations importable in its interpreter and names
the others.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import importlib.util
import platform
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import torch as th
from pettingzoo import ParallelEnv

from pursuit_evasion.config import ArenaConfig
from pursuit_evasion.parallel_env import PursuitEvasionParallelEnv

SCENARIO: dict[str, Any] = {
    "condition": 1,
    "reward": "standard",
    "observation": "standard",
    "evader_training_scale": 0.5,
}


@dataclasses.dataclass(frozen=True)
class Settings:
    """The hyper-parameters every implementation runs with (``zoo_configs/quick.yml``'s, 1 update per env step)."""

    batch_size: int = 256
    buffer_size: int = 100_000
    actor_lr: float = 1e-4
    critic_lr: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    ou_sigma: float = 0.2
    ou_theta: float = 0.15
    learning_starts: int = 2000
    actor_layers: tuple[int, ...] = (64, 64)
    critic_layers: tuple[int, int] = (256, 128)


@dataclasses.dataclass
class RunResult:
    """One training run of one implementation: its speeds, and the capture rate of its trained actors."""

    implementation: str
    n_envs: int
    seed: int
    env_steps: int
    timed_steps: int
    env_steps_per_s: float
    updates_per_s: float
    capture_rate: float | None
    wall_s: float


class ActorPolicy:
    """A peer's trained actors as a :class:`~sb3_maddpg.application.policies.PursuerPolicy`, so the project's
    evaluation drives them exactly as it drives an sb3-maddpg model.

    :param name: label in the result tables.
    :param actors: deterministic joint actor: observations ``[B, N, obs_dim]`` (float32 tensor) -> turns
        ``[B, N]`` or ``[B, N, 1]`` in [-1, 1].
    :param n_pursuers: number of pursuers the actors were trained for.
    """

    observation: str | None = "standard"

    def __init__(self, name: str, actors: Callable[[th.Tensor], th.Tensor], n_pursuers: int = 3) -> None:
        self.name = name
        self._actors = actors
        self.n_pursuers = n_pursuers

    def check_pursuer_count(self, n_pursuers: int) -> None:
        """Raise ``ValueError`` unless the scenario has the number of pursuers the actors were trained for."""
        if n_pursuers != self.n_pursuers:
            raise ValueError(f"{self.name} was trained with {self.n_pursuers} pursuers, the scenario has {n_pursuers}")

    def act(
        self, observations: np.ndarray, pursuer_poses: np.ndarray, evader_pose: np.ndarray, config: ArenaConfig
    ) -> np.ndarray:
        """Deterministic turns ``[B, N]`` from observations ``[B, N, obs_dim]`` (the poses are unused)."""
        self.check_pursuer_count(config.n_pursuers)
        with th.no_grad():
            turns = self._actors(th.as_tensor(np.asarray(observations, dtype=np.float32)))
        return turns.reshape(observations.shape[0], observations.shape[1]).double().numpy()


def capture_rate(policy: Any, episodes: int, max_steps: int | None = None) -> float:
    """Capture rate of ``policy`` over ``episodes`` episodes of the project's protocol (condition 1, full-strength
    Voronoi evader, deterministic actions, starts of seed 0, the 2500-step limit unless ``max_steps``)."""
    from sb3_maddpg.application.evaluation import evaluate_policy_on_condition

    limit = {} if max_steps is None else {"max_steps": max_steps}
    return evaluate_policy_on_condition(policy, condition=1, n_episodes=episodes, seed=0, **limit).capture_rate


def updates_per_second(update: Callable[[], Any], reps: int) -> float:
    """Updates per second of ``update`` (one gradient update on the filled buffer, no env) over ``reps`` calls."""
    start = time.perf_counter()
    for _ in range(reps):
        update()
    return reps / (time.perf_counter() - start)


def make_parallel_env() -> PursuitEvasionParallelEnv:
    """The benchmark's scenario as the PettingZoo parallel env every peer takes."""
    return PursuitEvasionParallelEnv(**SCENARIO)


# --- sb3-maddpg -----------------------------------------------------------------------------------------------


def train_sb3_maddpg(
    n_envs: int,
    seed: int,
    steps: int,
    settings: Settings,
    update_reps: int,
    replay_buffer_kwargs: dict[str, Any] | None = None,
    actor_layers: tuple[int, ...] | None = None,
    **policy_options: Any,
) -> tuple:
    """sb3-maddpg's MADDPG on ``PursuitEvasionVecEnv`` (``n_envs`` arenas, ``gradient_steps=n_envs``);
    ``policy_options`` are added to its ``policy_kwargs`` and ``replay_buffer_kwargs`` go to its buffer (the
    ablations: ``actor_output_scale=0.1`` for ``sb3-maddpg-vanish``, ``ortho_init=True`` for ``sb3-maddpg-ortho``,
    ``sample_without_replacement=True`` for ``sb3-maddpg-noreplace``, and for ``sb3-maddpg-factored``
    ``actor_layers`` (instead of the settings' sizes) with ``actor_linear_layers``).

    :return: ``(policy, timed_steps, seconds, updates_per_s)``: the trained actors as a ``PursuerPolicy``, the env
        steps timed (after ``learning_starts``), their wall seconds, and updates/s of ``model.train`` alone.
    """
    from stable_baselines3.common.logger import configure

    from pursuit_evasion import PursuitEvasionVecEnv
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.policies import ModelPursuerPolicy

    env = PursuitEvasionVecEnv(n_envs, seed=seed, **SCENARIO)
    model = MADDPG(
        "MlpPolicy",
        env,
        learning_rate=settings.actor_lr,
        critic_learning_rate=settings.critic_lr,
        buffer_size=settings.buffer_size,
        learning_starts=settings.learning_starts,
        batch_size=settings.batch_size,
        tau=settings.tau,
        target_update_interval=1,
        gamma=settings.gamma,
        train_freq=1,
        gradient_steps=n_envs,
        action_noise="ornstein-uhlenbeck",
        policy_kwargs={
            "net_arch": {"pi": list(actor_layers or settings.actor_layers), "qf": list(settings.critic_layers)},
            "critic_action_layer": 1,
            **policy_options,
        },
        replay_buffer_kwargs=replay_buffer_kwargs,
        torch_threads=1,
        seed=seed,
    )
    model.set_logger(configure(None, []))
    model.learn(settings.learning_starts)  # uniform random actions, no update: untimed
    before = model.num_timesteps
    start = time.perf_counter()
    model.learn(steps - before, reset_num_timesteps=False)
    seconds = time.perf_counter() - start
    start = time.perf_counter()
    model.train(gradient_steps=update_reps, batch_size=settings.batch_size)
    updates_per_s = update_reps / (time.perf_counter() - start)
    return ModelPursuerPolicy(model.policy, name="sb3-maddpg"), model.num_timesteps - before, seconds, updates_per_s


# --- TorchRL --------------------------------------------------------------------------------------------------


def _torchrl_critic(obs_dim: int, n_agents: int, settings: Settings) -> th.nn.Module:
    """The paper's centralised critic from TorchRL's ``MultiAgentMLP``: each agent's critic maps the joint
    observation -> 256 (ReLU), concatenates the joint action, -> 128 (ReLU) -> 1; no parameter sharing."""
    from torchrl.modules import MultiAgentMLP

    first, second = settings.critic_layers

    class CentralisedCritic(th.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.observation_layer = MultiAgentMLP(
                n_agent_inputs=obs_dim,
                n_agent_outputs=first,
                n_agents=n_agents,
                centralised=True,
                share_params=False,
                depth=0,
                activation_class=th.nn.ReLU,
                activate_last_layer=True,
            )
            self.head = MultiAgentMLP(
                n_agent_inputs=first + n_agents,
                n_agent_outputs=1,
                n_agents=n_agents,
                centralised=False,
                share_params=False,
                depth=1,
                num_cells=second,
                activation_class=th.nn.ReLU,
            )

        def forward(self, observation: th.Tensor, action: th.Tensor) -> th.Tensor:
            hidden = self.observation_layer(observation)  # [..., n_agents, 256]
            joint_action = action.flatten(-2).unsqueeze(-2).expand(*hidden.shape[:-1], n_agents)
            return self.head(th.cat([hidden, joint_action], dim=-1))

    return CentralisedCritic()


def train_torchrl(n_envs: int, seed: int, steps: int, settings: Settings, update_reps: int) -> tuple:
    """TorchRL's MADDPG as its multi-agent DDPG tutorial builds it: ``PettingZooWrapper`` around the parallel env
    (``SerialEnv`` of ``n_envs`` copies), ``MultiAgentMLP`` actors with ``TanhDelta``, the critic above,
    ``DDPGLoss`` with TD(0) targets and ``SoftUpdate``, a ``Collector`` with ``init_random_frames`` and
    ``OrnsteinUhlenbeckProcessModule`` (Table 1's process: theta 0.15, sigma 0.2, dt 1, no annealing).

    :return: as :func:`train_sb3_maddpg`.
    """
    from tensordict.nn import TensorDictModule, TensorDictSequential
    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, RandomSampler, TensorDictReplayBuffer
    from torchrl.envs import InitTracker, PettingZooWrapper, SerialEnv, TransformedEnv
    from torchrl.modules import MultiAgentMLP, OrnsteinUhlenbeckProcessModule, ProbabilisticActor, TanhDelta
    from torchrl.objectives import DDPGLoss, SoftUpdate, ValueEstimators

    th.manual_seed(seed)
    group = "pursuer"

    def make_env(index: int = 0) -> PettingZooWrapper:
        return PettingZooWrapper(make_parallel_env(), seed=seed + index, categorical_actions=False)

    base = make_env() if n_envs == 1 else SerialEnv(n_envs, [lambda i=i: make_env(i) for i in range(n_envs)])
    env = TransformedEnv(base, InitTracker())  # the OU noise restarts where is_init is set
    n_agents, obs_dim = env.observation_spec[group, "observation"].shape[-2:]  # (a SerialEnv has no group_map)
    action_spec = env.full_action_spec_unbatched[group, "action"]

    actor_net = MultiAgentMLP(
        n_agent_inputs=obs_dim,
        n_agent_outputs=1,
        n_agents=n_agents,
        centralised=False,
        share_params=False,
        depth=len(settings.actor_layers),
        num_cells=list(settings.actor_layers),
        activation_class=th.nn.ReLU,
    )
    policy = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=[(group, "observation")], out_keys=[(group, "param")]),
        spec=action_spec,
        in_keys=[(group, "param")],
        out_keys=[(group, "action")],
        distribution_class=TanhDelta,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=False,
    )
    noise = OrnsteinUhlenbeckProcessModule(
        spec=action_spec,
        eps_init=1.0,
        eps_end=1.0,  # no annealing of the noise's scale (Table 1's constant process)
        theta=settings.ou_theta,
        sigma=settings.ou_sigma,
        dt=1.0,
        action_key=(group, "action"),
        is_init_key="is_init",
    )
    exploration = TensorDictSequential(policy, noise)
    critic = TensorDictModule(
        _torchrl_critic(obs_dim, n_agents, settings),
        in_keys=[(group, "observation"), (group, "action")],
        out_keys=[(group, "state_action_value")],
    )
    # target actors and target critics, as MADDPG (TorchRL's default has no target actor)
    loss = DDPGLoss(actor_network=policy, value_network=critic, delay_actor=True, delay_value=True, loss_function="l2")
    loss.set_keys(
        state_action_value=(group, "state_action_value"),
        reward=(group, "reward"),
        done=(group, "done"),
        terminated=(group, "terminated"),
    )
    loss.make_value_estimator(ValueEstimators.TD0, gamma=settings.gamma)
    target_updater = SoftUpdate(loss, tau=settings.tau)
    actor_optimizer = th.optim.Adam(loss.actor_network_params.flatten_keys().values(), lr=settings.actor_lr)
    critic_optimizer = th.optim.Adam(loss.value_network_params.flatten_keys().values(), lr=settings.critic_lr)
    buffer = TensorDictReplayBuffer(
        storage=LazyTensorStorage(settings.buffer_size), sampler=RandomSampler(), batch_size=settings.batch_size
    )

    def update() -> None:
        # the tutorial's order: the actor's step first (its loss holds the critic's weights, which the critic's
        # step would change in place), then the critic's; both losses come from one forward pass
        losses = loss(buffer.sample())
        for name, optimizer in (("loss_actor", actor_optimizer), ("loss_value", critic_optimizer)):
            losses[name].backward()
            optimizer.step()
            optimizer.zero_grad()
        target_updater.step()

    collector = Collector(
        env,
        exploration,
        frames_per_batch=n_envs,
        total_frames=steps,
        init_random_frames=settings.learning_starts,
    )
    frames, timed, start = 0, 0, 0.0
    for batch in collector:
        buffer.extend(batch.reshape(-1))
        frames += batch.numel()
        if frames <= settings.learning_starts:
            start = time.perf_counter()  # the timer runs from the last random step on
            continue
        for _ in range(batch.numel()):
            update()
        timed += batch.numel()
    seconds = time.perf_counter() - start
    collector.shutdown()
    updates_per_s = updates_per_second(update, update_reps)

    def actors(observations: th.Tensor) -> th.Tensor:
        return th.tanh(actor_net(observations))  # TanhDelta's deterministic action in [-1, 1]

    return ActorPolicy("TorchRL", actors, n_agents), timed, seconds, updates_per_s


# --- AgileRL --------------------------------------------------------------------------------------------------


class UngroupedAgents(ParallelEnv):
    """``env`` with agent ids ``pursuer0 ..`` for ``pursuer_0 ..``, nothing else changed.

    AgileRL reads ids of the form ``<group>_<index>`` as one group of homogeneous agents and gives the group one
    shared actor and one shared critic (its documentation's "Agent Definitions"); ids without the ``_<index>``
    give each pursuer its own actor and critic, as in the other implementations here.
    """

    def __init__(self, env: ParallelEnv) -> None:
        self.env = env
        self.metadata = env.metadata
        self._inner = {agent.replace("_", ""): agent for agent in env.possible_agents}
        self._outer = {inner: outer for outer, inner in self._inner.items()}
        self.possible_agents = list(self._inner)

    @property
    def agents(self) -> list[str]:  # type: ignore[override]
        return [self._outer[agent] for agent in self.env.agents]

    def observation_space(self, agent: str) -> Any:
        return self.env.observation_space(self._inner[agent])

    def action_space(self, agent: str) -> Any:
        return self.env.action_space(self._inner[agent])

    def _rename(self, values: dict[str, Any]) -> dict[str, Any]:
        return {self._outer[agent]: value for agent, value in values.items()}

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        obs, infos = self.env.reset(seed=seed, options=options)
        return self._rename(obs), self._rename(infos)

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        results = self.env.step({self._inner[agent]: action for agent, action in actions.items()})
        return tuple(self._rename(values) for values in results)  # type: ignore[return-value]

    def close(self) -> None:
        self.env.close()


def train_agilerl(n_envs: int, seed: int, steps: int, settings: Settings, update_reps: int) -> tuple:
    """AgileRL's MADDPG, driven as its own off-policy multi-agent loop (``train_multi_agent_off_policy``) drives
    it, without the evolutionary population: ``PzDummyVecEnv`` around the parallel env (``AsyncPettingZooVecEnv``
    of ``n_envs`` worker processes for n envs), ``agent.get_action`` -> ``env.step`` -> ``MultiAgentTransition``
    into its ``ReplayBuffer`` (``done`` = termination), ``n_envs // learn_step`` calls of ``agent.learn`` on
    ``memory.sample(batch_size)`` per step, ``reset_action_noise`` for the envs whose episode ended. Its OU noise
    with ``theta=0.15, expl_noise=0.2, dt=1`` is Table 1's process. ``learning_starts`` uniform random steps first
    (AgileRL's loop has ``learning_delay`` but acts with the noisy actors during it).

    The networks are AgileRL's own classes passed as ``actor_networks`` / ``critic_networks``, because its default
    builds the critic from the actor's config: actor ``DeterministicActor`` (an encoder MLP then a head MLP, each
    with at least one hidden layer): obs -> 64 (ReLU) -> 64 (linear latent) -> 64 (ReLU) -> 1 (tanh), the 64-64
    actor's functions with its middle layer factored into two linear maps; critic ``ContinuousQNetwork``: joint
    observation -> 256 (ReLU) -> concat joint action -> 128 (ReLU) -> 1, as in the other implementations. No layer
    norm (AgileRL's MLPs default to it).

    :return: as :func:`train_sb3_maddpg`.
    """
    from agilerl.algorithms import MADDPG as AgileMADDPG
    from agilerl.components.data import MultiAgentTransition, transition_to_tensordict
    from agilerl.components.replay_buffer import ReplayBuffer
    from agilerl.networks import ContinuousQNetwork, DeterministicActor
    from agilerl.utils.algo_utils import concatenate_spaces
    from agilerl.vector import AsyncPettingZooVecEnv, PzDummyVecEnv
    from gymnasium import spaces

    th.manual_seed(seed)
    rng = np.random.default_rng(seed)
    if n_envs == 1:
        env = PzDummyVecEnv(UngroupedAgents(make_parallel_env()))
    else:
        env = AsyncPettingZooVecEnv([lambda: UngroupedAgents(make_parallel_env()) for _ in range(n_envs)])
    agent_ids = list(env.possible_agents)
    observation_spaces = [env.single_observation_space(agent) for agent in agent_ids]
    action_spaces = [env.single_action_space(agent) for agent in agent_ids]
    first, second = settings.critic_layers
    hidden = list(settings.actor_layers)
    actors = [
        DeterministicActor(
            observation_space,
            action_space,
            encoder_config={
                "hidden_size": hidden[:1],
                "activation": "ReLU",
                "output_activation": "Identity",
                "layer_norm": False,
            },
            head_config={"hidden_size": hidden[1:], "activation": "ReLU", "layer_norm": False},
            latent_dim=hidden[0],
        )
        for observation_space, action_space in zip(observation_spaces, action_spaces, strict=True)
    ]
    for actor in actors:
        actor.encoder.disable_mutations()
    joint_observation = spaces.Dict(dict(zip(agent_ids, observation_spaces, strict=True)))
    critics = [
        ContinuousQNetwork(
            joint_observation,
            concatenate_spaces(action_spaces),
            head_config={"hidden_size": [second], "activation": "ReLU", "layer_norm": False},
            latent_dim=first,
            max_latent_dim=first,
        )
        for _ in agent_ids
    ]
    agent = AgileMADDPG(
        observation_spaces,
        action_spaces,
        agent_ids=agent_ids,
        O_U_noise=True,
        expl_noise=settings.ou_sigma,
        vect_noise_dim=n_envs,
        theta=settings.ou_theta,
        dt=1.0,
        batch_size=settings.batch_size,
        lr_actor=settings.actor_lr,
        lr_critic=settings.critic_lr,
        learn_step=1,
        gamma=settings.gamma,
        tau=settings.tau,
        actor_networks=actors,
        critic_networks=critics,
    )
    agent.set_training_mode(True)
    memory = ReplayBuffer(settings.buffer_size)

    def update() -> None:
        agent.learn(memory.sample(agent.batch_size))

    obs, info = env.reset(seed=seed)
    frames, timed, start = 0, 0, 0.0
    while frames < steps:
        if frames < settings.learning_starts:
            raw_action = {a: rng.uniform(-1.0, 1.0, (n_envs, 1)).astype(np.float32) for a in agent_ids}
            action = raw_action  # the action spaces are [-1, 1]: AgileRL's rescaling is the identity
        else:
            action, raw_action = agent.get_action(obs=obs, infos=info)
        next_obs, reward, termination, truncation, info = env.step(action)
        transition = transition_to_tensordict(
            MultiAgentTransition(obs=obs, action=raw_action, reward=reward, next_obs=next_obs, done=termination)
        )
        transition.batch_size = th.Size([n_envs])
        memory.add(transition)
        if frames >= settings.learning_starts:
            for _ in range(n_envs // agent.learn_step):
                update()
            timed += n_envs
        elif frames + n_envs >= settings.learning_starts:
            start = time.perf_counter()  # the timer runs from the last random step on
        frames += n_envs
        obs = next_obs
        done = np.logical_or(
            np.stack([np.asarray(termination[a], dtype=bool) for a in agent_ids]),
            np.stack([np.asarray(truncation[a], dtype=bool) for a in agent_ids]),
        ).all(axis=0)
        agent.reset_action_noise(list(np.flatnonzero(done)))
    seconds = time.perf_counter() - start
    env.close()
    updates_per_s = updates_per_second(update, update_reps)
    trained = [agent.actors[a].eval() for a in agent_ids]

    def joint_actors(observations: th.Tensor) -> th.Tensor:
        return th.stack([actor(observations[:, i]) for i, actor in enumerate(trained)], dim=1)

    return ActorPolicy("AgileRL", joint_actors, len(agent_ids)), timed, seconds, updates_per_s


# --- BenchMARL ------------------------------------------------------------------------------------------------

if importlib.util.find_spec("benchmarl") is not None:  # its Experiment pickles the task and the callbacks
    from benchmarl.environments.pettingzoo.common import PettingZooClass
    from benchmarl.experiment.callback import Callback

    class PursuitEvasionTask(PettingZooClass):
        """The benchmark's scenario as a BenchMARL task: TorchRL's ``PettingZooWrapper`` around the parallel env
        (one group, ``pursuer``), continuous actions, no global state, 2,500-step episodes."""

        def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: int | None, device: Any) -> Callable:
            from torchrl.envs import PettingZooWrapper

            return lambda: PettingZooWrapper(make_parallel_env(), categorical_actions=True, seed=seed, device=device)

        def supports_continuous_actions(self) -> bool:
            return True

        def supports_discrete_actions(self) -> bool:
            return False

        def has_state(self) -> bool:
            return False

        def has_render(self, env: Any) -> bool:
            return False

        def max_steps(self, env: Any) -> int:
            return 2500

        @staticmethod
        def env_name() -> str:
            return "pursuit_evasion"

    class BenchmarlTimer(Callback):
        """Wall time from the last of ``learning_starts`` random steps to the end of the experiment."""

        def __init__(self, learning_starts: int) -> None:
            super().__init__()
            self.learning_starts = learning_starts
            self.frames, self.start = 0, 0.0

        def on_batch_collected(self, batch: Any) -> None:
            self.frames += batch.numel()
            if self.frames <= self.learning_starts:
                self.start = time.perf_counter()


def train_benchmarl(n_envs: int, seed: int, steps: int, settings: Settings, update_reps: int) -> tuple:
    """BenchMARL's MADDPG through its ``Experiment``, as its "creating a new task" example adds an env: a
    ``TaskClass`` (here the PettingZoo one's, with ``get_env_fun`` returning TorchRL's ``PettingZooWrapper``
    around the parallel env), ``MaddpgConfig(share_param_critic=False, delay_value=True)``, ``MlpConfig`` actor
    and critic, ``ExperimentConfig`` with ``off_policy_collected_frames_per_batch = n_envs`` (``SerialEnv`` of
    ``n_envs`` envs, BenchMARL's batching of a non-vectorised env) and ``off_policy_n_optimizer_steps = n_envs``:
    1 update per env step. BenchMARL's MADDPG explores with ``AdditiveGaussianModule`` (no OU noise): its sigma
    held at 0.2. It has one learning rate: the critic's optimizer is set to 3e-4 after the experiment is built.

    :return: as :func:`train_sb3_maddpg`.
    """
    import tempfile

    from benchmarl.algorithms import MaddpgConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    config = ExperimentConfig.get_from_yaml()
    config.sampling_device = config.train_device = config.buffer_device = "cpu"
    config.share_policy_params = False
    config.gamma = settings.gamma
    config.lr = settings.actor_lr
    config.adam_eps = 1e-8  # torch's (and SB3's) default; BenchMARL's is 1e-6
    config.clip_grad_val = None  # no gradient clipping, as the others
    config.polyak_tau = settings.tau
    config.exploration_eps_init = config.exploration_eps_end = settings.ou_sigma
    config.max_n_frames = steps
    config.off_policy_collected_frames_per_batch = n_envs
    config.off_policy_n_envs_per_worker = n_envs
    config.off_policy_n_optimizer_steps = n_envs
    config.off_policy_train_batch_size = settings.batch_size
    config.off_policy_memory_size = settings.buffer_size
    config.off_policy_init_random_frames = settings.learning_starts
    config.evaluation = False
    config.render = False
    config.loggers = []
    config.create_json = False
    config.checkpoint_at_end = False
    config.save_folder = tempfile.mkdtemp(prefix="bench_peers_benchmarl_")

    def mlp(cells: list[int]) -> MlpConfig:
        return MlpConfig(num_cells=cells, layer_class=th.nn.Linear, activation_class=th.nn.ReLU)

    timer = BenchmarlTimer(settings.learning_starts)
    experiment = Experiment(
        task=PursuitEvasionTask("PURSUIT_EVASION", {}),
        algorithm_config=MaddpgConfig(
            share_param_critic=False, loss_function="l2", delay_value=True, use_tanh_mapping=True
        ),
        model_config=mlp(list(settings.actor_layers)),
        critic_model_config=mlp(list(settings.critic_layers)),
        seed=seed,
        config=config,
        callbacks=[timer],
    )
    (group,) = experiment.group_map
    for param_group in experiment.optimizers[group]["loss_value"].param_groups:
        param_group["lr"] = settings.critic_lr
    experiment.run()
    seconds = time.perf_counter() - timer.start
    timed = max(0, timer.frames - settings.learning_starts)
    updates_per_s = updates_per_second(lambda: experiment._optimizer_loop(group), update_reps)
    actor = experiment.algorithm.get_policy_for_loss(group)  # the trained actors, without the noise module

    def actors(observations: th.Tensor) -> th.Tensor:
        td = TensorDict(
            {group: TensorDict({"observation": observations}, batch_size=observations.shape[:2])},
            batch_size=observations.shape[:1],
        )
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            return actor(td)[group, "action"]

    return ActorPolicy("BenchMARL", actors, len(experiment.group_map[group])), timed, seconds, updates_per_s


# --- driver ---------------------------------------------------------------------------------------------------

IMPLEMENTATIONS: dict[str, tuple[str | None, Callable[..., tuple]]] = {
    # name: (module it needs, trainer); both batch n envs
    "sb3-maddpg": (None, train_sb3_maddpg),
    "TorchRL": ("torchrl", train_torchrl),
    "AgileRL": ("agilerl", train_agilerl),
    "BenchMARL": ("benchmarl", train_benchmarl),
    # ablations of the differences against a peer, run only when named in --only
    "sb3-maddpg-vanish": (None, functools.partial(train_sb3_maddpg, actor_output_scale=0.1)),
    "sb3-maddpg-ortho": (None, functools.partial(train_sb3_maddpg, ortho_init=True)),
    "sb3-maddpg-noreplace": (
        None,
        functools.partial(train_sb3_maddpg, replay_buffer_kwargs={"sample_without_replacement": True}),
    ),
    # AgileRL's actor (obs -> 64 -> 64 linear -> 64 -> 1): the 64-64 functions with the second layer factored
    "sb3-maddpg-factored": (
        None,
        functools.partial(train_sb3_maddpg, actor_layers=(64, 64, 64), actor_linear_layers=[1]),
    ),
}
#: Implementations that run only when ``--only`` names them.
ABLATIONS = {"sb3-maddpg-vanish", "sb3-maddpg-ortho", "sb3-maddpg-noreplace", "sb3-maddpg-factored"}

#: Peers that cannot be installed beside constraints.txt's pins (pip's resolver), so each runs in a venv of its own
#: that pins its versions in the file named (with the project installed there too; docs/benchmarks.md has the
#: commands). Where the peer is not importable, the run says so and goes on without it.
OWN_VENV = {
    "AgileRL": (
        "agilerl 2.58.0 needs pettingzoo<1.27 (constraints.txt: pettingzoo==1.28.0) and tensordict==0.13.0 "
        "(torchrl 0.14.1 needs tensordict>=0.14.3,<0.15)",
        "benchmarks/constraints-agilerl.txt",
    ),
    "BenchMARL": (
        "benchmarl 1.5.2 needs torchrl>=0.10,<0.12 (constraints.txt: torchrl==0.14.1, which needs tensordict>=0.14.3)",
        "benchmarks/constraints-benchmarl.txt",
    ),
}


def run_one(name: str, n_envs: int, seed: int, steps: int, settings: Settings, args: argparse.Namespace) -> RunResult:
    """Train ``name`` for ``steps`` env steps with ``n_envs`` envs, then evaluate its actors (unless
    ``args.episodes`` is 0)."""
    th.set_num_threads(1)
    trainer = IMPLEMENTATIONS[name][1]
    start = time.perf_counter()
    policy, timed, seconds, updates_per_s = trainer(n_envs, seed, steps, settings, args.update_reps)
    rate = capture_rate(policy, args.episodes, args.eval_max_steps) if args.episodes and n_envs == 1 else None
    return RunResult(
        implementation=name,
        n_envs=n_envs,
        seed=seed,
        env_steps=steps,
        timed_steps=timed,
        env_steps_per_s=timed / seconds,
        updates_per_s=updates_per_s,
        capture_rate=rate,
        wall_s=time.perf_counter() - start,
    )


def available(only: list[str] | None) -> list[str]:
    """The implementations that can run in this interpreter (of ``only`` if given); prints which cannot, and why."""
    names = []
    for name, (module, _) in IMPLEMENTATIONS.items():
        if (only and name not in only) or (name in ABLATIONS and not (only and name in only)):
            continue
        if module is None or importlib.util.find_spec(module) is not None:
            names.append(name)
        elif name in OWN_VENV:
            why, constraints = OWN_VENV[name]
            print(
                f"not run: {name}: {module} is not importable in this interpreter. It cannot be installed beside "
                f"constraints.txt ({why}); it runs in a venv of its own ({constraints}, docs/benchmarks.md)"
            )
        else:
            print(
                f"not run: {name}: {module} is not importable in this interpreter (pip install -c constraints.txt "
                f"-e '.[peers]' in the project's venv)"
            )
    return names


def print_table(results: list[RunResult], markdown: bool) -> None:
    """Medians over seeds per (implementation, n_envs), with the ratios against sb3-maddpg at the same n_envs."""
    groups: dict[tuple[str, int], list[RunResult]] = {}
    for r in results:
        groups.setdefault((r.implementation, r.n_envs), []).append(r)
    medians = {
        key: (
            statistics.median(r.env_steps_per_s for r in runs),
            statistics.median(r.updates_per_s for r in runs),
            [r.capture_rate for r in runs if r.capture_rate is not None],
        )
        for key, runs in groups.items()
    }
    header = "| implementation | envs | env-steps/s | vs sb3-maddpg | updates/s alone | vs sb3-maddpg "
    header += "| capture rate (median; per seed) | seeds |"
    lines = [header, "|---|---|---|---|---|---|---|---|"]
    for (name, n_envs), (env_rate, update_rate, rates) in medians.items():
        base = medians.get(("sb3-maddpg", n_envs))
        env_ratio = f"{env_rate / base[0]:.2f}x" if base else "-"
        update_ratio = f"{update_rate / base[1]:.2f}x" if base else "-"
        capture = "-"
        if rates:
            capture = f"{100 * statistics.median(rates):.0f}% ({', '.join(f'{100 * c:.0f}' for c in rates)})"
        seeds = len(groups[(name, n_envs)])
        lines.append(
            f"| {name} | {n_envs} | {env_rate:.0f} | {env_ratio} | {update_rate:.0f} | {update_ratio} "
            f"| {capture} | {seeds} |"
        )
    if markdown:
        print("\n".join(lines))
    else:
        for line in lines[:1] + lines[2:]:
            print(line.replace("|", " ").strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10_000, help="env steps per capture run (1 env), warm-up included")
    parser.add_argument("--learning-starts", type=int, default=2000, help="uniform random steps first (no update)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--episodes", type=int, default=100, help="evaluation episodes per trained run (0: none)")
    parser.add_argument("--batched-steps", type=int, default=3000, help="env steps of the 8-env speed runs (1 seed)")
    parser.add_argument("--update-reps", type=int, default=200, help="updates of the update-only timing")
    parser.add_argument(
        "--only",
        nargs="+",
        choices=list(IMPLEMENTATIONS),
        metavar="NAME",
        help=f"run only these: {', '.join(IMPLEMENTATIONS)}",
    )
    parser.add_argument("--markdown", action="store_true", help="print the table as markdown")
    parser.add_argument("--eval-max-steps", type=int, help=argparse.SUPPRESS)  # (--quick: shorter episodes)
    parser.add_argument(
        "--quick", action="store_true", help="CI-sized: 300 steps (200 random), 1 seed, 2 episodes of <= 300 steps"
    )
    args = parser.parse_args()
    if args.quick:
        args.steps, args.learning_starts, args.seeds, args.episodes = 300, 200, [0], 2
        args.batched_steps, args.update_reps, args.eval_max_steps = 296, 5, 300
    for flag, steps in (("--steps", args.steps), ("--batched-steps", args.batched_steps)):
        if steps <= args.learning_starts:
            parser.error(
                f"{flag} {steps} must exceed --learning-starts {args.learning_starts} (only later steps are timed)"
            )
    settings = Settings(learning_starts=args.learning_starts)
    th.set_num_threads(1)
    names = available(args.only)
    print(
        f"torch {th.__version__}, 1 thread, {platform.processor() or platform.machine()}, "
        f"python {sys.version.split()[0]}"
    )
    print(f"PursuitEvasionParallelEnv {SCENARIO}; {settings}")
    plan = [(seed, name, 1, args.steps) for seed in args.seeds for name in names]
    plan += [(args.seeds[0], name, 8, args.batched_steps) for name in names]
    results = []
    start = time.perf_counter()
    for seed, name, n_envs, steps in plan:
        result = run_one(name, n_envs, seed, steps, settings, args)
        results.append(result)
        rate = "-" if result.capture_rate is None else f"{100 * result.capture_rate:.0f}%"
        print(
            f"{name:10s} envs {n_envs} seed {seed}: {result.env_steps_per_s:6.1f} env-steps/s, "
            f"{result.updates_per_s:6.1f} updates/s alone, capture {rate} ({result.wall_s:.0f} s)",
            flush=True,
        )
    print(f"{args.steps} env steps per capture run ({args.learning_starts} random), {args.episodes} episodes, ", end="")
    print(f"seeds {args.seeds}; total {time.perf_counter() - start:.0f} s")
    print_table(results, args.markdown)


if __name__ == "__main__":
    main()
