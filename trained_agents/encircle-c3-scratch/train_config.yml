# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared": the "standard_obs-matd3-cond-shared"
# run (standard_obs_matd3_cond_shared.yml, conditions "3+1+2": arenas 0, 3, 6 on condition 3, arenas 1, 4, 7 on
# condition 1 and arenas 2, 5 on condition 2; its seeds capture 83-99% in condition 1, median 91.4%) with one
# change, the condition mixture "3+1+1": arena b runs condition (3, 1, 1)[b mod 3], so the two condition-2 arenas
# run condition 1 (5 of the 8 arenas on condition 1) and the condition-3 arenas, with their evaders, stay as they
# were. For the condition-1 target (100% in every seed); condition 2 lies between the other two (the shared run,
# trained on condition 3 alone, caught 98.6-100% there). Evaluated in condition 3; 300k env steps, as before.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared.yml --seed 0 --eval-freq 37500 --eval-episodes 100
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
    condition: 3+1+1
