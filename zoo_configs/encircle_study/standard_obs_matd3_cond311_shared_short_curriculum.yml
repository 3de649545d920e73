# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-curriculum": the 1000-step
# configuration (standard_obs_matd3_cond311_shared_short.yml) with one change, an evader-strength curriculum: the
# training evader's turn rate stays at 50% for 100k env steps, rises linearly to 100% at 250k and stays there.
# Session 10 found that the training evader's strength trades condition 3 for condition 1 (50%: C3 100% median,
# C1 91%; 100%: C1 96%, C3 89.6%); the pursuers learn to encircle against the weak evader and should then learn
# the tail chases against the full one.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_curriculum.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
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
  callback:
    - sb3_maddpg.application.curriculum.EvaderCurriculumCallback:
        start_scale: 0.5
        end_scale: 1.0
        start_step: 100000
        end_step: 250000
