# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-075": the 1000-step-episode
# configuration (standard_obs_matd3_cond311_shared_short.yml, training evader at 50% turn rate) with one change, the
# training evader at 75% of its turn rate, between it and standard_obs_matd3_cond311_shared_short_full.yml (100%).
# Why: at 100% the condition-1 evaluations rose (93-100% at 225-300k in 3 seeds) but condition 3 was learned later
# and worse (best models 87-96% against 99.6-100% at 50%); the 50% configuration's seed-0 model captures 100% of
# condition-1 episodes against a 75% evader, 96.7% against the full-strength one.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_075.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False)"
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
    evader_training_scale: 0.75
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
