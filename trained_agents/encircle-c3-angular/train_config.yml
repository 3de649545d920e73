# Encircling study (docs/experiments.md), run "angular-matd3-mix": the "nearest-matd3-mix" run (nearest_matd3_mix.yml:
# the N-independent "nearest" observation, one shared actor, half the arenas on `flee`; 0-1% in its one seed) with one
# change, the observation "angular": the same relative poses, but the two teammates are the angular neighbours around
# the evader (counter-clockwise first) instead of the two nearest, plus the angle to each. The nearest-first slots
# swap whenever the two teammates are equally far, which is what an even encirclement looks like; these keep
# their teammate while the pursuers keep their order around the evader.
#
#   sb3-maddpg train zoo_configs/encircle_study/angular_matd3_mix.yml --seed 0 --eval-freq 37500 --eval-episodes 100
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 225000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, share_actor=True, append_agent_id=False, n_critics=2)"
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
    observation: angular
    evader: voronoi+flee
