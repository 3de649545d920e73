"""MADDPG (Lowe et al. 2017) as a Stable-Baselines3 off-policy algorithm, with the MATD3 options.

``MADDPG.train`` is the paper's Algorithm 1 update: critic targets, critic losses, actor losses, target
update, in the style of SB3's ``TD3.train``.
"""

from __future__ import annotations

import contextlib
import warnings
from collections import deque
from collections.abc import Iterator
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise, VectorizedActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, ReplayBufferSamples, Schedule
from stable_baselines3.common.utils import FloatSchedule, safe_mean, update_learning_rate
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, unwrap_vec_normalize

from sb3_maddpg.common.buffers import MultiAgentReplayBuffer
from sb3_maddpg.common.noise import paper_ou_noise, pink_noise, pink_processes, reseed_pink_noise
from sb3_maddpg.common.utils import multi_agent_dims
from sb3_maddpg.maddpg.policies import (
    MADDPG_FORMAT_VERSION,
    MADDPGPolicy,
    MlpPolicy,
    MultiAgentActor,
    MultiAgentCritic,
)

SelfMADDPG = TypeVar("SelfMADDPG", bound="MADDPG")

#: Constructor arguments that were removed, and the value that gives what the code now does. Models saved with
#: them still load: the keys are dropped, with a warning where the saved value asked for something else.
REMOVED_PARAMETERS: dict[str, Any] = {
    "gradients": None,  # "explicit" / "auto" / "autograd" all computed the same gradients as autograd does
    "actor_update": "after_critic",  # "with_critic" (a ~10% speed-up reusing the critics' forward) is gone
}

#: ``matmul_precision`` values per device type (torch's ``fp32_precision`` of the oneDNN / cuBLAS backend).
MATMUL_PRECISIONS: dict[str, tuple[str, ...]] = {"cpu": ("ieee", "bf16", "tf32"), "cuda": ("ieee", "tf32")}

#: ``info`` key from which ``rollout/time_to_capture_s`` is logged, when the env sets it at an episode's end
#: (the episode's simulated duration in seconds; the pursuit-evasion envs do).
EPISODE_SECONDS_KEY = "episode_seconds"

#: ``action_noise`` names that build the paper's Ornstein-Uhlenbeck noise (sigma 0.2, theta 0.15, Table 1).
OU_NOISE_NAMES: tuple[str, ...] = ("ornstein-uhlenbeck", "ou")
#: ``action_noise`` names: the paper's OU process, or pink noise of the same size (``pink_noise``).
NOISE_NAMES: tuple[str, ...] = (*OU_NOISE_NAMES, "pink")


def _check_number(name: str, value: Any, low: float, high: float = float("inf"), *, integer: bool = False) -> None:
    kind = "an int" if integer else "a number"
    ok_type = isinstance(value, int | np.integer) if integer else isinstance(value, int | float | np.number)
    if isinstance(value, bool) or not ok_type or not (low <= value <= high) or not np.isfinite(value):
        bounds = f">= {low}" if high == float("inf") else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be {kind} {bounds}, got {value!r}")


def _check_learning_rate(name: str, value: Any, optional: bool = False) -> None:
    if (optional and value is None) or callable(value):
        return
    if isinstance(value, bool) or not isinstance(value, int | float | np.number) or not (0 < value < float("inf")):
        also = ", None (same as learning_rate)" if optional else ""
        raise ValueError(f"{name} must be a number > 0, a schedule (progress remaining -> rate){also}, got {value!r}")


def _check_train_freq(value: Any) -> None:
    unit = getattr(value[1], "value", value[1]) if isinstance(value, tuple) and len(value) == 2 else None
    frequency = value[0] if unit in ("step", "episode") else value  # (n, "step") or SB3's TrainFreq
    if not (isinstance(frequency, int | np.integer) and not isinstance(frequency, bool) and frequency >= 1):
        raise ValueError(f"train_freq must be an int >= 1 or a tuple (int >= 1, 'step' | 'episode'), got {value!r}")


class MADDPG(OffPolicyAlgorithm):
    """
    Multi-Agent Deep Deterministic Policy Gradient (MADDPG), with the MATD3 extensions as options.

    Decentralised actors ``mu_i(o_i)`` and per-agent centralised critics ``Q_i(o_1..o_N, a_1..a_N)`` trained
    on per-agent rewards: equations (4)-(6) and Algorithm 1 of R. Lowe, Y. Wu, A. Tamar, J. Harb, P. Abbeel,
    I. Mordatch, "Multi-Agent Actor-Critic for Mixed Cooperative-Competitive Environments", NeurIPS 2017
    (https://arxiv.org/abs/1706.02275). MATD3 (Ackermann et al. 2019, https://arxiv.org/abs/1910.01465) is
    ``n_critics=2``, ``policy_delay=2`` and ``target_policy_noise > 0``. The environment follows the
    convention: observation ``Box(N, obs_dim)``, flat action ``Box(N * act_dim,)``, scalar team reward and
    ``info["agent_rewards"]`` of shape ``[N]``. Defaults are the paper's Table 1.

    :param policy: The policy: ``"MlpPolicy"`` or a ``MADDPGPolicy`` subclass.
    :param env: The environment to learn from (if registered in Gym, can be str).
    :param learning_rate: Learning rate of the actors' Adam optimizer (Table 1: 1e-4), a number or a
        schedule of the progress remaining (from 1 to 0).
    :param critic_learning_rate: Learning rate of the critics' optimizer (Table 1: 3e-4), a number or a
        schedule; ``None`` uses ``learning_rate``.
    :param buffer_size: Size of the replay buffer (Table 1: 1e6).
    :param learning_starts: Env steps collected before the first update; until then the actions are uniform
        random (or ``warmup_policy``'s).
    :param batch_size: Minibatch size of each gradient update (Table 1: 256).
    :param tau: Soft (Polyak) update coefficient of the target networks, in ``[0, 1]`` (Table 1: 0.001).
    :param gamma: Discount factor (Table 1: 0.99).
    :param train_freq: Update the model every ``train_freq`` env steps, or a tuple of a frequency and a unit such
        as ``(5, "step")`` or ``(2, "episode")``.
    :param gradient_steps: Gradient steps after each rollout (see ``train_freq``); ``-1`` does as many as env
        steps were collected.
    :param action_noise: Exploration noise added to the scaled actions: ``"ornstein-uhlenbeck"`` (default: the
        paper's OU process, sigma 0.2 and theta 0.15, one process per action dimension and env, restarted
        when that env's episode ends; see ``paper_ou_noise``), ``"pink"`` (pink noise of the same standard
        deviation, 0.38, held over up to 1000 steps, one process per action dimension and env, seeded by ``seed``
        and restarted when that env's episode ends; see ``pink_noise``), any SB3 ``ActionNoise`` sized
        ``N * act_dim``, or ``None``.
    :param replay_buffer_class: A ``MultiAgentReplayBuffer`` (the default when ``None``) or a subclass: it
        stores the per-agent rewards.
    :param replay_buffer_kwargs: Keyword arguments of the replay buffer.
    :param warmup_policy: What acts during the first ``learning_starts`` steps instead of uniform random
        actions: ``None`` or an object with SB3's ``predict(observation, deterministic=...)`` returning env-unit
        actions for a batch of unnormalised observations (e.g. a scripted controller giving demonstrations);
        the exploration noise is added to its actions. Not saved with the model.
    :param optimize_memory_usage: SB3's memory-efficient replay buffer (next observations not stored twice).
    :param target_update_interval: Soft-update the target networks every this many gradient steps, as
        TF-Agents' ``target_update_period`` (Table 1: 100).
    :param policy_delay: Update the actors once every ``policy_delay`` critic updates (MADDPG: 1, MATD3: 2).
    :param target_policy_noise: Standard deviation of the Gaussian noise added to the target actions (target
        policy smoothing; MADDPG: 0, MATD3: 0.2).
    :param target_noise_clip: Limit of the absolute value of the target policy smoothing noise.
    :param action_l2: Weight of an L2 penalty ``action_l2 * mean(mu_i(o_i)^2)`` on each actor's own scaled
        actions, as in OpenAI Baselines' DDPG+HER; it keeps the actions off the ``tanh`` saturation (paper: 0).
    :param preactivation_l2: Weight of an L2 penalty ``preactivation_l2 * mean(z_i^2)`` on each actor's output
        before its ``tanh`` (``mu_i = tanh(z_i)``), as the reference MADDPG code (openai/maddpg: ``p_reg * 1e-3``).
        Unlike ``action_l2`` it barely touches a bang-bang action (``|z|`` of 2-3 already turns fully) but pulls
        back an actor gone deep into saturation, where ``tanh'(z)`` is ~0 and the critic's gradient no longer
        reaches it (paper: 0).
    :param critic_burn_in: Gradient steps at the start of training in which only the critics learn; the actors stay
        at their initial weights until then (0: from the first update, the paper). For a residual policy on a
        scripted base (``env_kwargs.base_policy``): residual policy learning trains the critic alone for a burn-in
        period (Silver et al. 2018, "Residual Policy Learning"), because an untrained critic's action gradient
        moves a residual that starts at the base's behaviour away from it before the critic knows its values.
    :param matmul_precision: Precision of the float32 matmuls during ``train`` (torch's ``fp32_precision`` of the
        device's matmul backend, restored after): ``None`` leaves torch's setting alone, ``"ieee"`` exact
        float32, ``"bf16"`` (CPU, oneDNN) bfloat16 products with float32 accumulation, ``"tf32"`` (CUDA).
    :param torch_threads: Torch intra-op threads, set with ``th.set_num_threads`` when the model is set up
        (default 1: the networks are small); ``None`` leaves torch's setting alone.
    :param flush_denormal: ``True`` (default) calls ``th.set_flush_denormal(True)`` when the model is set up (a
        process-wide setting): float32 values below 1.2e-38 become 0, which keeps Adam's decaying moments of
        dead units out of slow denormal arithmetic (docs/benchmarks.md). ``False`` or ``None`` leaves torch alone.
    :param stats_window_size: Number of episodes over which the rollout statistics (capture rate, time to
        capture, episode length and reward) are averaged.
    :param tensorboard_log: Log location for tensorboard (``None``: no logging).
    :param policy_kwargs: Keyword arguments of the policy (``net_arch``, ``layer_norm``, ``n_critics``,
        ``critic_action_layer``, ``share_actor``, ``share_critic``, ``critic_input`` ... see ``MADDPGPolicy``).
    :param verbose: Verbosity level: 0 no output, 1 info messages (device, wrappers), 2 debug messages.
    :param seed: Seed of the pseudo random generators.
    :param device: Device (cpu, cuda, ...) of the networks; ``"auto"`` uses the GPU if there is one.
    :param _init_setup_model: Whether to build the networks and the buffer when the instance is created.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": MlpPolicy}
    policy: MADDPGPolicy
    actor: MultiAgentActor
    actor_target: MultiAgentActor
    critic: MultiAgentCritic
    critic_target: MultiAgentCritic

    def __init__(
        self,
        policy: str | type[MADDPGPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-4,
        critic_learning_rate: float | Schedule | None = 3e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 256,
        tau: float = 0.001,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 1,
        gradient_steps: int = 1,
        action_noise: ActionNoise | str | None = "ornstein-uhlenbeck",
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        warmup_policy: Any = None,
        optimize_memory_usage: bool = False,
        target_update_interval: int = 100,
        policy_delay: int = 1,
        target_policy_noise: float = 0.0,
        target_noise_clip: float = 0.5,
        action_l2: float = 0.0,
        preactivation_l2: float = 0.0,
        critic_burn_in: int = 0,
        matmul_precision: str | None = None,
        torch_threads: int | None = 1,
        flush_denormal: bool | None = True,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        if isinstance(action_noise, str) and action_noise not in NOISE_NAMES:
            raise ValueError(
                f"action_noise must be an SB3 ActionNoise, None or one of {NOISE_NAMES}, got {action_noise!r}"
            )
        if action_noise is not None and not isinstance(action_noise, str | ActionNoise):
            raise ValueError(f"action_noise must be an SB3 ActionNoise, None or a name, got {action_noise!r}")
        _check_learning_rate("learning_rate", learning_rate)
        _check_learning_rate("critic_learning_rate", critic_learning_rate, optional=True)
        _check_train_freq(train_freq)
        if gradient_steps != -1 or isinstance(gradient_steps, bool):
            _check_number("gradient_steps (or -1: as many as env steps)", gradient_steps, 1, integer=True)
        _check_number("stats_window_size", stats_window_size, 1, integer=True)
        for name, value in (("replay_buffer_kwargs", replay_buffer_kwargs), ("policy_kwargs", policy_kwargs)):
            if value is not None and not isinstance(value, dict):
                raise ValueError(f"{name} must be a dict or None, got {value!r}")
        if not isinstance(optimize_memory_usage, bool):
            raise ValueError(f"optimize_memory_usage must be True or False, got {optimize_memory_usage!r}")
        _check_number("buffer_size", buffer_size, 1, integer=True)
        _check_number("batch_size", batch_size, 1, integer=True)
        _check_number("learning_starts", learning_starts, 0, integer=True)
        _check_number("tau", tau, 0.0, 1.0)
        _check_number("gamma", gamma, 0.0, 1.0)
        _check_number("target_update_interval", target_update_interval, 1, integer=True)
        _check_number("policy_delay", policy_delay, 1, integer=True)
        _check_number("target_policy_noise", target_policy_noise, 0.0)
        _check_number("target_noise_clip", target_noise_clip, 0.0)
        _check_number("action_l2", action_l2, 0.0)
        _check_number("preactivation_l2", preactivation_l2, 0.0)
        _check_number("critic_burn_in", critic_burn_in, 0, integer=True)
        if torch_threads is not None:
            _check_number("torch_threads", torch_threads, 1, integer=True)
        if flush_denormal is not None and not isinstance(flush_denormal, bool):
            raise ValueError(f"flush_denormal must be True, False or None, got {flush_denormal!r}")
        all_precisions = sorted({p for values in MATMUL_PRECISIONS.values() for p in values})
        if matmul_precision is not None and matmul_precision not in all_precisions:
            raise ValueError(f"matmul_precision must be None or one of {all_precisions}, got {matmul_precision!r}")
        if warmup_policy is not None and not callable(getattr(warmup_policy, "predict", None)):
            raise ValueError(
                f"warmup_policy must be None or have a predict(observation, deterministic=...) method, "
                f"got {warmup_policy!r}"
            )
        if replay_buffer_class is not None and not (
            isinstance(replay_buffer_class, type) and issubclass(replay_buffer_class, MultiAgentReplayBuffer)
        ):
            raise ValueError(
                f"replay_buffer_class must be MultiAgentReplayBuffer or a subclass (it stores the per-agent "
                f"rewards), got {replay_buffer_class!r}"
            )
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise=None,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            optimize_memory_usage=optimize_memory_usage,
            n_steps=1,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            sde_support=False,
            supported_action_spaces=(spaces.Box,),
            support_multi_env=True,
        )
        # Converted to a noise object in _setup_model, once the action space is known
        self.action_noise = action_noise  # type: ignore[assignment]
        self.critic_learning_rate = critic_learning_rate
        self.target_update_interval = target_update_interval
        self.policy_delay = policy_delay
        self.target_policy_noise = target_policy_noise
        self.target_noise_clip = target_noise_clip
        self.action_l2 = float(action_l2)
        self.preactivation_l2 = float(preactivation_l2)
        self.critic_burn_in = int(critic_burn_in)
        self.warmup_policy = warmup_policy
        self.matmul_precision = matmul_precision
        self.torch_threads = torch_threads
        self.flush_denormal = flush_denormal
        self.maddpg_format_version = MADDPG_FORMAT_VERSION
        self._capture_length_buffer: deque | None = None
        self._capture_seconds_buffer: deque | None = None
        if self.env is not None:
            multi_agent_dims(self.observation_space, self.action_space)
            self._check_vec_normalize()

        if _init_setup_model:
            self._setup_model()

    def _check_vec_normalize(self, vec_normalize: VecNormalize | None = None) -> None:
        if vec_normalize is None:
            vec_normalize = self._vec_normalize_env
        if isinstance(vec_normalize, VecNormalize) and vec_normalize.norm_reward:
            raise ValueError(
                "VecNormalize(norm_reward=True) is not supported by MADDPG: it normalises the scalar team reward, "
                "but MADDPG learns from info['agent_rewards'] (per agent). Use VecNormalize(..., norm_reward=False) "
                "(observation normalisation works) or scale the rewards in the environment."
            )

    def _drop_removed_parameters(self) -> None:
        """Forget the attributes of :data:`REMOVED_PARAMETERS` that a loaded model brings (warning where the
        saved value asked for something this code no longer does)."""
        for name, current in REMOVED_PARAMETERS.items():
            if name not in self.__dict__:
                continue
            value = self.__dict__.pop(name)
            if current is not None and value != current:
                warnings.warn(
                    f"this model was saved with {name}={value!r}, an option that no longer exists: it continues "
                    f"with {name}={current!r}",
                    stacklevel=3,
                )

    def _setup_model(self) -> None:
        self._drop_removed_parameters()
        version = getattr(self, "maddpg_format_version", MADDPG_FORMAT_VERSION)
        if version > MADDPG_FORMAT_VERSION:
            raise ValueError(
                f"this model was saved with MADDPG format version {version}; this sb3_maddpg reads up to "
                f"{MADDPG_FORMAT_VERSION}: upgrade sb3_maddpg"
            )
        self.n_agents, self.agent_obs_dim, self.agent_act_dim = multi_agent_dims(
            self.observation_space, self.action_space
        )
        if self.torch_threads is not None:
            th.set_num_threads(self.torch_threads)
        if getattr(self, "flush_denormal", True):
            th.set_flush_denormal(True)
        if self.replay_buffer_class is None:
            self.replay_buffer_class = MultiAgentReplayBuffer
        if isinstance(self.action_noise, str) and self.action_noise != "pink":
            self.action_noise = paper_ou_noise(self.n_agents * self.agent_act_dim)
        super()._setup_model()  # seeds numpy, torch ... (set_random_seed)
        if self.action_noise == "pink":  # after the seeding, which would restart its generators
            self.action_noise = pink_noise(self.n_agents * self.agent_act_dim, self.n_envs, self.seed)
        self.critic_lr_schedule = (
            self.lr_schedule if self.critic_learning_rate is None else FloatSchedule(self.critic_learning_rate)
        )
        self._create_aliases()
        if self.matmul_precision is not None:
            allowed = MATMUL_PRECISIONS.get(self.device.type, ("ieee",))
            if self.matmul_precision not in allowed:
                raise ValueError(
                    f"matmul_precision {self.matmul_precision!r} is not available on device {self.device}: "
                    f"expected one of {allowed} (or None)"
                )
        update_learning_rate(self.actor.optimizer, self.lr_schedule(1.0))
        update_learning_rate(self.critic.optimizer, self.critic_lr_schedule(1.0))

    def _create_aliases(self) -> None:
        self.actor = self.policy.actor
        self.actor_target = self.policy.actor_target
        self.critic = self.policy.critic
        self.critic_target = self.policy.critic_target
        # parameter lists walked once, not at every update
        self._actor_params = list(self.actor.parameters())
        self._online_params = [*self.critic.parameters(), *self.actor.parameters()]
        self._target_params = [*self.critic_target.parameters(), *self.actor_target.parameters()]

    def _param_dtype(self) -> th.dtype:
        return self._actor_params[0].dtype

    @contextlib.contextmanager
    def _matmul_precision(self) -> Iterator[None]:
        """Set ``matmul_precision`` on the device's matmul backend for the duration of an update."""
        precision = getattr(self, "matmul_precision", None)
        if precision is None:
            yield
            return
        backend = th.backends.cuda.matmul if self.device.type == "cuda" else th.backends.mkldnn.matmul
        previous = backend.fp32_precision
        backend.fp32_precision = precision
        try:
            yield
        finally:
            backend.fp32_precision = previous

    def _update_targets(self) -> None:
        """Soft update of all target networks, ``target <- (1 - tau) * target + tau * online`` (SB3's
        ``polyak_update``, as two fused multi-tensor ops)."""
        with th.no_grad():
            th._foreach_mul_(self._target_params, 1.0 - self.tau)
            th._foreach_add_(self._target_params, self._online_params, alpha=self.tau)

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        """
        Set the environment (same spaces and number of envs as the model's); refuses a reward-normalising
        ``VecNormalize``.

        :param env: The environment for learning a policy
        :param force_reset: Force call to ``reset()`` before training
            to avoid unexpected behavior.
        """
        if isinstance(env, VecEnv):
            self._check_vec_normalize(unwrap_vec_normalize(env))
        super().set_env(env, force_reset=force_reset)

    def _update_learning_rates(self) -> None:
        progress = self._current_progress_remaining
        actor_lr = self.lr_schedule(progress)
        critic_lr = self.critic_lr_schedule(progress)
        self.logger.record("train/learning_rate", actor_lr)
        self.logger.record("train/critic_learning_rate", critic_lr)
        update_learning_rate(self.actor.optimizer, actor_lr)
        update_learning_rate(self.critic.optimizer, critic_lr)

    def critic_targets(self, replay_data: ReplayBufferSamples) -> th.Tensor:
        """The critics' regression targets of equation (5), ``[N, B]`` (no gradient):
        ``y_i = r_i + gamma * (1 - done) * min_c Q'_{i,c}(x', mu'_1(o'_1), ..., mu'_N(o'_N))``.

        With ``target_policy_noise > 0`` (MATD3) clipped Gaussian noise is added to the target actions;
        ``done`` excludes timeouts, so a truncated episode bootstraps.

        :param replay_data: a batch from the ``MultiAgentReplayBuffer``.
        """
        dtype = self._param_dtype()
        next_obs = replay_data.next_observations.to(dtype)
        with th.no_grad():
            next_actions = self.actor_target(next_obs)
            if self.target_policy_noise > 0:
                noise = th.randn_like(next_actions).mul_(self.target_policy_noise)
                noise = noise.clamp_(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (next_actions + noise).clamp_(-1.0, 1.0)
            next_q = self.critic_target(next_obs, next_actions).min(dim=0).values
            not_done = 1.0 - replay_data.dones.to(dtype).reshape(1, -1)
            return replay_data.rewards.to(dtype).T + not_done * self.gamma * next_q

    def critic_loss(self, replay_data: ReplayBufferSamples) -> tuple[th.Tensor, th.Tensor]:
        """Every agent's critic loss of equation (4), ``mean_b (Q_i(x, a_1..a_N) - y_i)^2`` summed over the
        critic copies (MATD3).

        :param replay_data: a batch from the ``MultiAgentReplayBuffer``.
        :return: the per-agent losses ``[N]`` (differentiable) and the Q-values ``[n_critics, N, B]``.
        """
        target_q = self.critic_targets(replay_data)
        obs = replay_data.observations.to(self._param_dtype())
        current_q = self.critic(obs, replay_data.actions.to(obs.dtype))
        return (current_q - target_q).square().mean(dim=2).sum(dim=0), current_q

    def joint_actions_for_actor_update(self, buffer_actions: th.Tensor, policy_actions: th.Tensor) -> th.Tensor:
        """Joint action each agent's critic evaluates in the actor update (equation (6)).

        Row ``i`` holds the replay buffer's actions for every agent except ``i``, whose action is
        ``mu_i(o_i)``.

        :param buffer_actions: ``[B, N * act_dim]``.
        :param policy_actions: ``[B, N * act_dim]`` (differentiable).
        :return: ``[N, B, N * act_dim]``.
        """
        n, ad = self.n_agents, self.agent_act_dim
        batch = buffer_actions.shape[0]
        own = th.eye(n, dtype=th.bool, device=buffer_actions.device).reshape(n, 1, n, 1)
        joint = th.where(own, policy_actions.reshape(1, batch, n, ad), buffer_actions.reshape(1, batch, n, ad))
        return joint.reshape(n, batch, n * ad)

    def actor_loss(self, replay_data: ReplayBufferSamples) -> th.Tensor:
        """Every agent's actor loss of equation (6), ``-mean_b Q_{i,1}(x, a_1, .., mu_i(o_i), .., a_N)``, plus
        ``action_l2 * mean(mu_i(o_i)^2)`` and ``preactivation_l2 * mean(z_i(o_i)^2)`` (``mu_i = tanh(z_i)``).

        Actor ``i`` only appears in its own agent's critic input, so one backward pass of the sum gives every
        actor the gradient of its own objective.

        :param replay_data: a batch from the ``MultiAgentReplayBuffer``.
        :return: the per-agent losses ``[N]`` (differentiable).
        """
        obs = replay_data.observations.to(self._param_dtype())
        preactivations = self.actor.preactivations(obs)
        actions = preactivations.tanh()
        joint = self.joint_actions_for_actor_update(replay_data.actions.to(obs.dtype), actions)
        per_agent = -self.critic(obs, joint, n_copies=1)[0].mean(dim=1)
        if self.action_l2 > 0:
            own = actions.reshape(obs.shape[0], self.n_agents, self.agent_act_dim)
            per_agent = per_agent + self.action_l2 * own.square().mean(dim=(0, 2))
        if self.preactivation_l2 > 0:
            own = preactivations.reshape(obs.shape[0], self.n_agents, self.agent_act_dim)
            per_agent = per_agent + self.preactivation_l2 * own.square().mean(dim=(0, 2))
        return per_agent

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        # Switch to train mode (this affects batch norm / dropout)
        self.policy.set_training_mode(True)
        self._update_learning_rates()
        assert self.replay_buffer is not None
        critic_losses, actor_losses, q_means = [], [], []
        with self._matmul_precision():
            for _ in range(gradient_steps):
                self._n_updates += 1
                replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)

                # Critics: regress Q_i(x, a) on y_i (equations (4)-(5))
                critic_loss, current_q = self.critic_loss(replay_data)
                critic_losses.append(critic_loss.detach())
                q_means.append(current_q[0].detach().mean(dim=1))
                self.critic.optimizer.zero_grad(set_to_none=True)
                critic_loss.sum().backward()
                self.critic.optimizer.step()

                # Delayed policy updates (MATD3; every step for MADDPG), after the critics' burn-in: ascend Q_i
                # along mu_i (equation (6))
                if self._n_updates % self.policy_delay == 0 and self._n_updates > self.critic_burn_in:
                    actor_loss = self.actor_loss(replay_data)
                    actor_losses.append(actor_loss.detach())
                    self.actor.optimizer.zero_grad(set_to_none=True)
                    # gradients for the actors only: autograd skips the critics' weight gradients
                    actor_loss.sum().backward(inputs=self._actor_params)
                    self.actor.optimizer.step()

                if self._n_updates % self.target_update_interval == 0:
                    self._update_targets()

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        critic_mean = th.stack(critic_losses).mean(dim=0).tolist()
        q_mean_values = th.stack(q_means).mean(dim=0).tolist()
        self.logger.record("train/critic_loss", float(np.mean(critic_mean)))
        for i in range(self.n_agents):
            self.logger.record(f"train/critic_loss_{i}", critic_mean[i])
            self.logger.record(f"train/q_mean_{i}", q_mean_values[i])
        if actor_losses:
            actor_mean = th.stack(actor_losses).mean(dim=0).tolist()
            self.logger.record("train/actor_loss", float(np.mean(actor_mean)))
            for i in range(self.n_agents):
                self.logger.record(f"train/actor_loss_{i}", actor_mean[i])

    def set_random_seed(self, seed: int | None = None) -> None:
        """SB3's seeding (python, numpy, torch, the action space), and a pink noise's generators: SB3's OU process
        draws from numpy's global generator, pink noise from its own."""
        super().set_random_seed(seed)
        if seed is not None:
            reseed_pink_noise(self.action_noise, seed)

    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ) -> tuple[int, BaseCallback]:
        self._check_vec_normalize()
        processes = pink_processes(self.action_noise)
        if processes is not None and len(processes) != self.env.num_envs:
            # a model loaded into an env of another size: SB3 would deep-copy one process (identical noise in every
            # env) or keep the wrong count; pink noise is drawn again, one independent process per env
            self.action_noise = pink_noise(self.n_agents * self.agent_act_dim, self.env.num_envs, self.seed)
        elif isinstance(self.action_noise, VectorizedActionNoise) and self.action_noise.n_envs != self.env.num_envs:
            # SB3 keeps a loaded model's count (its actions would not broadcast): one fresh process per env
            base = self.action_noise.base_noise
            base.reset()
            num_envs = self.env.num_envs
            self.action_noise = base if num_envs == 1 else VectorizedActionNoise(base, num_envs)
        if self._capture_length_buffer is None or reset_num_timesteps:
            self._capture_length_buffer = deque(maxlen=self._stats_window_size)
        if getattr(self, "_capture_seconds_buffer", None) is None or reset_num_timesteps:
            self._capture_seconds_buffer = deque(maxlen=self._stats_window_size)
        return super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)

    def _update_info_buffer(self, infos: list[dict[str, Any]], dones: np.ndarray | None = None) -> None:
        super()._update_info_buffer(infos, dones)
        if dones is None:
            return
        if self._capture_length_buffer is None:
            self._capture_length_buffer = deque(maxlen=self._stats_window_size)
        if getattr(self, "_capture_seconds_buffer", None) is None:
            self._capture_seconds_buffer = deque(maxlen=self._stats_window_size)
        assert self._capture_seconds_buffer is not None
        for idx, info in enumerate(infos):
            episode = info.get("episode")
            if dones[idx] and info.get("is_success") and episode is not None:
                self._capture_length_buffer.append(episode["l"])
                if EPISODE_SECONDS_KEY in info:
                    self._capture_seconds_buffer.append(info[EPISODE_SECONDS_KEY])

    def dump_logs(self) -> None:
        """
        Write log data: SB3's, plus ``rollout/capture_rate`` (fraction of the last ``stats_window_size``
        episodes that ended with ``info["is_success"]``), ``rollout/time_to_capture`` (their mean length in
        env steps, over the successful ones) and, when the env reports ``info["episode_seconds"]`` at an
        episode's end, ``rollout/time_to_capture_s`` (the same in simulated seconds).
        """
        if self.ep_success_buffer:
            self.logger.record("rollout/capture_rate", safe_mean(self.ep_success_buffer))
        if self._capture_length_buffer:
            self.logger.record("rollout/time_to_capture", safe_mean(self._capture_length_buffer))
        if getattr(self, "_capture_seconds_buffer", None):
            self.logger.record("rollout/time_to_capture_s", safe_mean(self._capture_seconds_buffer))
        super().dump_logs()

    def learn(
        self: SelfMADDPG,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "MADDPG",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfMADDPG:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        warmup = getattr(self, "warmup_policy", None)
        if warmup is None or self.num_timesteps >= learning_starts:
            return super()._sample_action(learning_starts, action_noise, n_envs)
        # the warm-up controller sees the raw observations (VecNormalize keeps them aside)
        raw = self._last_original_obs if self._vec_normalize_env is not None else self._last_obs
        assert raw is not None and isinstance(self.action_space, spaces.Box)
        unscaled, _ = warmup.predict(raw, deterministic=True)
        unscaled = np.asarray(unscaled, dtype=np.float64).reshape(n_envs, -1)
        scaled = np.clip(self.policy.scale_action(unscaled), -1.0, 1.0)
        if action_noise is not None:
            scaled = np.clip(scaled + action_noise(), -1.0, 1.0)
        return self.policy.unscale_action(scaled), scaled

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "warmup_policy",
            "actor",
            "critic",
            "actor_target",
            "critic_target",
            "_actor_params",
            "_online_params",
            "_target_params",
        ]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts = ["policy", "actor.optimizer", "critic.optimizer"]
        return state_dicts, []
