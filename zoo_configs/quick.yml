# A minutes-long run on condition 1 (the README's first command): the standard solution's reward and observation
# (section 4.1), Table 1's parameters (see maddpg.yml) except for size and target updates: 30,000 steps over
# 4 arenas, a 100,000-transition buffer, 2,000 random steps first, and the targets updated every step with
# tau = 0.005 (SB3's TD3 default) instead of 0.001 every 100 updates, which barely moves in 30,000 steps.
# The standard reward learns to capture within these minutes (100% on 50 evaluation episodes after ~12,000 steps
# here); the encircling reward needs far longer (the paper: ~2M steps; zoo_configs/maddpg.yml).
#
#   sb3-maddpg train zoo_configs/quick.yml --run-dir runs/quick && sb3-maddpg evaluate runs/quick --condition 1

PursuitEvasion-Standard-C1-v0:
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
  tau: 0.005
  target_update_interval: 1
  train_freq: 1
  gradient_steps: 1
  action_noise: ornstein-uhlenbeck
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500
