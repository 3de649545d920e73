# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short": the shipped configuration
# (standard_obs_matd3_cond311_shared.yml: the standard observation, one shared actor, MATD3 options, half the
# condition-3 arenas on `flee`, conditions "3+1+1") with one change, training episodes of 1000 steps (100 s)
# instead of 2500. At 2500 steps the 8 arenas see only ~120 starts in 300k env steps (a few long, correlated
# chases), and the seeds learn late (100% at 75k-300k); at 1000 steps they see 2.5 times as many, and the good
# policies' captures (15-80 s) still fit in an episode. Timeouts are truncations (bootstrapped), so the value
# targets stay those of the unending task; evaluations still run the protocol's 2500 steps (250 s).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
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
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
