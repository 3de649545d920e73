# Encircling study (docs/experiments.md), run "pooled-matd3-own": the "pooled-matd3" run (pooled_matd3.yml, 0-6%
# in 2 seeds) with one actor per pursuer instead of one shared actor; nothing else changed. With the sharing run
# (standard_obs_matd3_shared.yml) it tells whether the observation or the sharing keeps "pooled" from learning.
#
#   sb3-maddpg train zoo_configs/encircle_study/pooled_matd3_own.yml --seed 0 --eval-freq 37500 --eval-episodes 100

PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2)"
  n_envs: 8
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  learning_rate: 0.0001
  critic_learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  target_update_interval: 1
  train_freq: 1
  gradient_steps: 2
  action_noise: ornstein-uhlenbeck
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500
    observation: pooled
