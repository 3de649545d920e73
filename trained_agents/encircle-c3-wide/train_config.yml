# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-wide-burnin-l2-1-90k":
# standard_obs_matd3_cond311_shared_short_pink_residual_wall_burnin_l2_1_90k.yml (the shipped encircle-c3's
# configuration) with one change, the base: encircle_wall_wide (encircle_wall with a ring of 8 evader turning radii
# while the spread is uneven and a full turn at 126 degrees). Why: on encircle_wall the residual keeps flee (99-100%)
# in the seeds that meet item 3 but holds 4-8 pursuers in two seeds of six; encircle_wall_wide alone captures 100% in
# conditions 1-3 and 99.4-100% with 4-8 pursuers (500 episodes), 92% against flee. The question: does the residual
# keep that base's figures while it learns?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_wide_burnin_l2_1_90k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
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
  action_l2: 1.0
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle_wall_wide
