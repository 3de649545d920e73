PursuitEvasion-Encircle-C3-v0:
  action_l2: 1.0
  action_noise: pink
  batch_size: 256
  buffer_size: 300000
  critic_burn_in: 5000
  critic_learning_rate: 0.0003
  env_kwargs:
    base_policy: encircle_wall_pinned
    condition: 3+1+1
    evader: voronoi+flee
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
  gamma: 0.99
  gradient_steps: 2
  learning_rate: 0.0001
  learning_starts: 10000
  n_envs: 8
  n_timesteps: 90000
  normalize: false
  policy: MlpPolicy
  policy_delay: 2
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1,
    n_critics=2, share_actor=True, append_agent_id=False)
  target_noise_clip: 0.5
  target_policy_noise: 0.2
  target_update_interval: 1
  tau: 0.005
  train_freq: 1
