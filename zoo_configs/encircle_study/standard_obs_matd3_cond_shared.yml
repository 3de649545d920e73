# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond-shared": the "standard_obs-matd3-mix-shared"
# run (standard_obs_matd3_mix_shared.yml: 3 of 3 seeds learn condition 3; their models capture 70-83% in
# condition 1, where the evader is slower) with one change, the training arenas spread over the three conditions
# (condition "3+1+2": arena b runs condition (3, 1, 2)[b mod 3], so 3 of the 8 arenas run condition 3, 3 run
# condition 1 and 2 run condition 2), for the condition-1 target (100%). Evaluated in condition 3, as before.
# 300k env steps instead of 225k: with 3 arenas in 8 on condition 3 the seeds start capturing later (seeds 0-2
# ran with 225k, seed 1 was then resumed to 300k; seeds 3 and up ran 300k; docs/experiments.md).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond_shared.yml --seed 0 --eval-freq 37500 --eval-episodes 100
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
    max_steps: 2500
    observation: standard
    evader: voronoi+flee
    condition: 3+1+2
