# Encircling study (docs/experiments.md), run "standard_obs-matd3": the "standard_obs" run (standard_obs.yml), which
# reached 94% at 37.5k steps and collapsed to 1% by 75k, with the MATD3 options (twin critics, policy delay 2,
# target policy smoothing 0.2; Ackermann et al. 2019) against the critics' overestimation; nothing else changed.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3.yml --seed 0 --eval-freq 37500 --eval-episodes 100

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
    observation: standard
