# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-criticln": the pink-noise
# 1000-step configuration (standard_obs_matd3_cond311_shared_short_pink.yml) with one change, a LayerNorm after every
# hidden layer of the critics (`layer_norm='critic'`; the actor unchanged). Why: every configuration's 100-episode
# condition-3 evaluations swing between checkpoints (100% -> 26% -> 40% in one seed), so the best model is a
# selection among unstable policies; a LayerNorm in the critic is the usual remedy for an unstable off-policy critic
# (Ball et al., ICML 2023; Nauman et al., "Bigger, Regularized, Optimistic", 2024). Session 5's LayerNorm run put it
# in the actor too, on another observation, where the actor saturated.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_criticln.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False, layer_norm='critic')"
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
