# MADDPG hyper-parameters in rl-baselines3-zoo's format, for both solutions of the paper in all three conditions.
#
#   sb3-maddpg train zoo_configs/maddpg.yml --env-id PursuitEvasion-Encircle-C3-v0
#   python -m sb3_maddpg.zoo train --algo maddpg --env PursuitEvasion-Encircle-C3-v0 -conf zoo_configs/maddpg.yml
#
# Env ids (registered by pursuit_evasion.registration when pursuit_evasion is imported, as both commands do): one id per scenario,
# PursuitEvasion-{Encircle,Standard}-C{1,2,3}-v0 = PursuitEvasion-v0 with condition and reward fixed. One id per
# scenario rather than env_kwargs blocks because the zoo looks hyper-parameters up by env id and builds its
# evaluation env from the id alone (the YAML's env_kwargs reach the training env only): with these ids the zoo's
# evaluation episodes run the right condition against the full-strength evader, as the paper's testing episodes.
# env_kwargs hold only the training curriculum (paper 3.3: evader turn rate at 50% while training) and Table 1's
# episode limit (2500 steps = 250 s at dt = 0.1 s, the simulator's default).
#
# Table 1: replay buffer 1e6, OU noise sigma 0.2 / damping 0.15, target update rate 0.001 every 100 updates,
# batch 256, actor lr 1e-4, critic lr 3e-4, gamma 0.99; one gradient step per environment step (paper 3.1).
# Not in the paper: actor layers (64-64; the paper says only "fully connected"), learning_starts (10,000 random
# steps) and n_timesteps (2M: where Fig. 1 converges, ~7,000 episodes).
#
# Noise: `action_noise: ornstein-uhlenbeck` (a MADDPG argument) builds the paper's TF-Agents OU process
# x <- 0.85 x + N(0, 0.2^2) per step, one process per pursuer. The zoo's `noise_type: ornstein-uhlenbeck` with
# `noise_std: 0.2` would instead build SB3's OrnsteinUhlenbeckActionNoise with its default dt = 0.01 (increments of
# std 0.02 and a ~670-step correlation time), a different process from Table 1, so it is not used here; both
# commands accept noise_type/noise_std with the zoo's meaning.
#
# Critic: observations -> 256 -> (concat joint action) -> 128 -> 1 (paper 3.1), critic_action_layer=1.

PursuitEvasion-Encircle-C1-v0: &paper
  n_timesteps: 2000000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1)"
  n_envs: 1
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  learning_rate: 0.0001
  critic_learning_rate: 0.0003
  gamma: 0.99
  tau: 0.001
  target_update_interval: 100
  train_freq: 1
  gradient_steps: 1
  action_noise: ornstein-uhlenbeck
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500

PursuitEvasion-Encircle-C2-v0: *paper
PursuitEvasion-Encircle-C3-v0: *paper

# The standard solution (Singh et al. 2020's reward and observation, section 4.1), same training parameters.
PursuitEvasion-Standard-C1-v0: *paper
PursuitEvasion-Standard-C2-v0: *paper
PursuitEvasion-Standard-C3-v0: *paper
