# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-75k": the residual
# policy on the scripted encircler (standard_obs_matd3_cond311_shared_short_pink_residual.yml) with one change, a
# 75k env-step budget instead of 300k. Why: in its first two seeds the 37.5k evaluation is the best (C3 99 / 100%,
# C1 and C2 100%), and seed 0 collapsed after it (18% at 75k, 3% at 112.5k). With nothing in the configuration that
# depends on the budget, a seed's first 75k steps are the 300k run's; evaluated every 12.5k steps (the command
# below) the best checkpoint of the early phase is found on a finer grid.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml --seed 0 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 75000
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
  action_noise: pink
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
