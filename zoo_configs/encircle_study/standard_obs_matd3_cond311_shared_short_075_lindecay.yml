# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-075-lindecay": the 75%
# training-evader configuration (standard_obs_matd3_cond311_shared_short_075.yml: condition 1 97.4% median, condition
# 3 95.0% with one seed at 72.2%) with one change, both learning rates decaying linearly to 0 over the 300k steps,
# which in the 50% configuration kept condition 3 at 99.8-100% at every seed's best checkpoint.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_075_lindecay.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False)"
  n_envs: 8
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  learning_rate: lin_0.0001
  critic_learning_rate: lin_0.0003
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
    evader_training_scale: 0.75
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
