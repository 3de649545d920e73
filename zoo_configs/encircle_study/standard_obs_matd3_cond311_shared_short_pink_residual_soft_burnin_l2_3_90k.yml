# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-soft-burnin-l2-3-90k":
# standard_obs_matd3_cond311_shared_short_pink_residual_soft_burnin_l2_1_150k.yml (the shipped encircle-c3's
# configuration) with one change, a three times stronger penalty on the residual (action_l2: 3.0), run to 90k as
# that configuration's seeds 2-5 were. Why: its six seeds' best models all meet item 3, but five of its six runs drift
# after their first 5-30k env steps of actor updates (condition 3's time grows to 57-97 s, its rate dips to 35-60% at
# some evaluation in seeds 0, 2, 3 and 5), so the shipped model is an early one kept by the periodic evaluation. Does
# a stronger pull toward the base stop the drift, and does it keep the fall in wall captures (22 -> 7-9% in seeds 1
# and 4) that the residual learns?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_soft_burnin_l2_3_90k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 90000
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
  critic_burn_in: 5000
  action_l2: 3.0
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle_soft
