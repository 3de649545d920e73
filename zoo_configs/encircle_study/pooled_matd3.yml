# Encircling study (docs/experiments.md), run "pooled-matd3": the "body-matd3" run (body_matd3.yml) with the
# teammates pooled (observation: pooled: sums of angular harmonics around the evader, mean distance, centroid,
# nearest distance) instead of picked as the two angular neighbours, whose slots swap when teammates cross in
# angle; nothing else changed. Tests the hypothesis that the swap is what keeps "body" from learning. Base: the
# incircle reward, one shared actor without agent id (so it can drive any N), MATD3 options, the shipped agents'
# budget configuration: Table 1 except 8 arenas x 2 gradient steps per vector step and tau = 0.005 every update.
#
#   sb3-maddpg train zoo_configs/encircle_study/pooled_matd3.yml --seed 0 --eval-freq 37500 --eval-episodes 100

PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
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
    observation: pooled
