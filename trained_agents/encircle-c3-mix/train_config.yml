# Encircling study (docs/experiments.md), run "standard_obs-matd3-mix": the "standard_obs-matd3" run
# (standard_obs_matd3.yml: 3 of 3 seeds reached 83-94% in condition 3; its seed 0 is trained_agents/encircle-c3-standard,
# which captures 19% against the `flee` evader it never met) with one change, half the training arenas run `flee`
# (evader "voronoi+flee": arena b runs evader b mod 2). The periodic evaluations still run the Voronoi evader alone.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_mix.yml --seed 0 --eval-freq 37500 --eval-episodes 100
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 225000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2)"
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
    max_steps: 2500
    observation: standard
    evader: voronoi+flee
