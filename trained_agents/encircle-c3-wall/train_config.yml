# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-wall-burnin-l2-1-90k":
# the shipped encircle-c3's configuration (standard_obs_matd3_cond311_shared_short_pink_residual_soft_burnin_l2_1_150k.yml)
# with one change, the base: encircle_wall (encircle_soft with its slots on the ring's open arc where the ring crosses
# the wall), run to 90k env steps (the soft runs' best models came at 5-90k). Why: the soft base's standoffs at the wall
# (flee 85%, 4 pursuers 80%) are what the learned residual on it could not remove (flee 42-83%, 4 pursuers 78-98%);
# the wall base alone captures flee in 100% of 200 episodes and 4 pursuers in 97%. The question: does the residual
# keep item 3 on this base, and keep flee and 4-8 pursuers where the base has them?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_wall_burnin_l2_1_90k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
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
    base_policy: encircle_wall
