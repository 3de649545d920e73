# A minutes-long run on condition 1 (the README's first command): Table 1's parameters (see maddpg.yml) except
# for size: 30,000 steps over 4 arenas, a 100,000-transition buffer and 2,000 random steps first. It shows the
# whole pipeline working end to end; it is far too short to learn the paper's policy (about 2M steps).
#
#   sb3-maddpg train zoo_configs/quick.yml --run-dir runs/quick && sb3-maddpg evaluate runs/quick --condition 1

PursuitEvasion-Encircle-C1-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1)"
  n_envs: 4
  buffer_size: 100000
  learning_starts: 2000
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
