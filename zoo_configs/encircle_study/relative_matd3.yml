# Encircling study (docs/experiments.md), run "relative-matd3": the "pooled-matd3" run (pooled_matd3.yml, 0-6% in
# 2 seeds) without the control circle's quantities and the world-frame evader position (observation: relative):
# "standard", which learns (also with one shared actor), carries neither; "body" and "pooled", which did not,
# both do. Nothing else changed: one shared actor without agent id, MATD3 options, the budget configuration.
#
#   sb3-maddpg train zoo_configs/encircle_study/relative_matd3.yml --seed 0 --eval-freq 37500 --eval-episodes 100

PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, share_actor=True, append_agent_id=False, n_critics=2)"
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
    observation: relative
