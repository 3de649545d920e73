# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-full": the 1000-step-episode
# configuration (standard_obs_matd3_cond311_shared_short.yml) with one change, the training evader at full strength
# (evader_training_scale 1.0, the paper's 3.3 curriculum off). Why: that configuration's models fail condition 1 in
# 5-13% of the protocol's episodes by tail chases (the evader as fast as the pursuers, followed at 15-35 m from one
# side until the time limit), and seed 0's best model captures 96.7% of 300 condition-1 episodes against the
# full-strength evader but 100% against the 75% and the 50% (training) turn rates: the failures are the turns the
# training evader cannot make.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_full.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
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
  action_noise: ornstein-uhlenbeck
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
