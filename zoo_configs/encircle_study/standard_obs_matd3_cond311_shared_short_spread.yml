# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-spread": the 1000-step
# configuration (standard_obs_matd3_cond311_shared_short.yml) with one change, the spread term added to the incircle
# reward (`w_spread: 1.0`: every pursuer gets -1 x the mean resultant length of the pursuers' bearings from the
# evader, 0 when they surround it evenly, 1 when they are one pack; docs/environment.md). The learned agents fail
# against `flee` as one pack on the inside of the evader's wall loop (mean resultant 1.00), and their condition-1
# failures are tail chases: both are pursuers on one side of the evader.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_spread.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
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
    evader_training_scale: 0.5
    w_spread: 1.0
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
