# Encircling study (docs/experiments.md), run "angular-matd3-mix-id": the "angular-matd3-mix" run
# (angular_matd3_mix.yml: seed 0 learned, seeds 1 and 2 stuck) with one change, the shared actor also reads the
# pursuer's index (one-hot, append_agent_id=True), which makes the policy N-dependent again. A diagnostic, not a
# candidate: the standard observation with a shared actor without an index learns on seed 1, and its teammate slots
# (index order) give each pursuer a fixed role, where "angular"'s (counter-clockwise, clockwise) are the same for
# all. If the index rescues seed 1, what the stuck seeds lack is a way to break the pursuers' symmetry.
#
#   sb3-maddpg train zoo_configs/encircle_study/angular_matd3_mix_id.yml --seed 1 --eval-freq 37500 --eval-episodes 100
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 225000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, share_actor=True, append_agent_id=True, n_critics=2)"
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
