# Encircling study (docs/experiments.md), run "nearest-matd3-preact": the "nearest-matd3" run (nearest_matd3.yml:
# learned in 1 of 3 seeds) with one change, the reference MADDPG code's penalty on the actor's pre-tanh output
# (preactivation_l2: 0.001, openai/maddpg's p_reg * 1e-3). Why: the stuck runs' actors had gone deep into tanh
# saturation (median |z| 6.5 on a stuck checkpoint: every pursuer turning one way at full rate, circling in
# place 68 m from the evader), where tanh'(z) ~ 1e-5 and the critic's gradient no longer reaches them.
#
#   sb3-maddpg train zoo_configs/encircle_study/nearest_matd3_preact.yml --seed 0 --eval-freq 37500 --eval-episodes 100
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 225000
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
  preactivation_l2: 0.001
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500
    observation: nearest
