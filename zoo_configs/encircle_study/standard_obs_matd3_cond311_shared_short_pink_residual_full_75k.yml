# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-full-75k": the 75k
# residual configuration (standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml) with one change, the
# training evader at full strength (`evader_training_scale: 1.0` instead of the paper's 0.5). Why: in the failing
# seeds the residual cancels the encircler's turns and the pursuers wander with the exploration noise, yet 78-95% of
# their training episodes still end in a capture: against the half-strength evader the cancelled encircler costs
# little, so nothing holds the residual to its base. Against the evaluation's evader the encircler alone captures
# 51.6% in condition 3 and the wandering pack 2-6%.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_full_75k.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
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
    evader_training_scale: 1.0
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
