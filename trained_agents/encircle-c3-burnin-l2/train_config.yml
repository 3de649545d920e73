# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin-l2-1-75k":
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_75k.yml with one change, an L2 penalty on the residual
# (action_l2: 1.0). Why: after the burn-in every seed passes through (or misses) its good region and drifts on to
# cancelling the encircler's turns while its noisy training returns get worse (-527 -> -1166 in seed 2): the actor
# follows the critic where the data do not support it. A penalty toward the base (action_l2: 10 held the residual
# at zero, 1.0 slowed the drift on the soft base) prices the last step of that drift, from softening (|a| ~ 0.8)
# to cancelling (|a| = 1).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_75k.yml --seed 0 --eval-freq 5000 --eval-episodes 50 --eval-condition 3 1 2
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
  critic_burn_in: 5000
  action_l2: 1.0
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
