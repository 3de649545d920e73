# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-stdreward-75k":
# standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml (the residual on the deadbeat `encircle`) with one
# change, the standard solution's reward instead of the incircle reward (the env id PursuitEvasion-Standard-C3-v0). Why: the
# residual passes through 99-100% in condition 3 and then drifts to cancelling its base, with and without the
# critic's burn-in, while its noisy training episodes keep capturing 78-95%: the incircle reward may not tell the
# drift from the good residual. The standard reward learns capture within 12k env steps from scratch.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_stdreward_75k.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Standard-C3-v0:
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
