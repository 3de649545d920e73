# The configuration that trained the shipped agents (trained_agents/*/): Table 1 except where a 2-core CPU and a
# ~90-minute budget forced a change, stated here and in trained_agents/README.md:
#   - 8 arenas per step and 2 gradient steps per vector step (replay ratio 1/4 of the paper's 1 update per env step),
#   - target networks updated every step with tau = 0.005 (SB3's TD3 default) instead of tau = 0.001 every 100
#     updates: at Table 1's rate the targets move 63% of the way in 100k updates, too slow for ~600k updates,
#   - n_timesteps 2.4M env steps (the paper: ~2M at 1 update per step).
# Everything else (buffer 1e6, batch 256, actor lr 1e-4, critic lr 3e-4, gamma 0.99, OU sigma 0.2 / theta 0.15,
# 2500-step episodes, training evader at 50% turn rate, critic 256 -> concat action -> 128) is Table 1's.
#
#   sb3-maddpg train trained_agents/train_config.yml --env-id PursuitEvasion-Encircle-C3-v0 --seed 0

PursuitEvasion-Encircle-C3-v0: &budget
  n_timesteps: 2400000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1)"
  n_envs: 8
  buffer_size: 1000000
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

PursuitEvasion-Standard-C3-v0: *budget

PursuitEvasion-Encircle-C1-v0: *budget
