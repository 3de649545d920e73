# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-c1full": the 1000-step
# configuration (standard_obs_matd3_cond311_shared_short.yml) with one change, the condition-1 arenas train against
# the full-strength evader while the condition-3 arenas keep the paper's 50% (`evader_training_scale: "0.5+1+1"`,
# one factor per entry of `condition: "3+1+1"`). Session 10 found the condition-1 failures to be turns the 50%
# evader cannot make, and the all-arenas 100% and curriculum runs lost condition 3 as its arenas' evader hardened;
# this gives condition 1 its turns and leaves condition 3's arenas as they were.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_c1full.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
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
    evader_training_scale: 0.5+1+1
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
