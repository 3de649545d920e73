# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-soft-burnin-l2-1-150k":
# standard_obs_matd3_cond311_shared_short_pink_residual_soft_l2_1_75k.yml with one change, the critics learn alone for
# their first 5,000 gradient steps (critic_burn_in: 5000), run to 150k env steps. Equivalently
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_75k.yml (burn-in + action_l2: 1, six of six seeds
# learn and hold on the deadbeat encircler) with base_policy: encircle_soft. Why: on the soft base action_l2: 1 alone
# drifts slowly worse from the base's 100% in C3 (18.8 -> 69.3 s by 62.5k in seed 0); the burn-in is what made the
# deadbeat residual's first actor updates follow a critic that knows the base. The question: does the soft residual
# then hold (or improve the base's 22% of captures near the wall, 85% against flee) for 120k env steps of actor updates?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_soft_burnin_l2_1_150k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 150000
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
    base_policy: encircle_soft
