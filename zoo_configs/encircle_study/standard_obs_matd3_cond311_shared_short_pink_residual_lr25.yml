# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-lr25": the residual
# policy on the scripted encircler (standard_obs_matd3_cond311_shared_short_pink_residual.yml) with one change, the
# actor's learning rate at 2.5e-5 instead of 1e-4, on a 150k env-step budget (nothing in the configuration depends on
# the budget, so this compares with the first 150k steps of the 300k runs). Why: the residual runs swing between
# checkpoints 12.5k env steps apart (condition 3: 100 -> 7 -> 100 -> 100 -> 11%): the good policy sits next to a cliff
# (its residual cancels most of the encircler's saturated turns, 84% of them of the opposite sign), and a slower
# actor should stay near it for longer.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_lr25.yml --seed 0 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 150000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False)"
  n_envs: 8
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  learning_rate: 0.000025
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
