# Encircling study (docs/experiments.md), run "body-own": the "body" run (body.yml) with one actor per pursuer
# instead of one shared actor; nothing else changed. Separates the observation from the parameter sharing (the
# standard-observation run, one actor per pursuer, learned; the body one, shared, did not by 75k steps).
#
#   sb3-maddpg train zoo_configs/encircle_study/body_own.yml --seed 0 --eval-freq 37500 --eval-episodes 100

PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1)"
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
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500
    observation: body
