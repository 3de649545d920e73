# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink": the 1000-step
# configuration (standard_obs_matd3_cond311_shared_short.yml) with one change, pink exploration noise
# (`action_noise: pink`, Eberhard et al., ICLR 2023) instead of Table 1's OU process, at the same standard deviation
# (0.38). The OU process forgets in ~7 steps (0.7 s); against `flee` the pursuers run as one pack, and capturing it
# takes one pursuer that leaves the pack for seconds, a deviation pink noise holds (and the tail chases of
# condition 1 are won by cutting a corner, another held turn).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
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
