# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-residual-normal01-75k": the 75k
# residual configuration (standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml) with one change, the
# exploration noise: Gaussian with standard deviation 0.1 (`noise_type: normal`, `noise_std: 0.1`) instead of pink
# noise at 0.38. Why: in the failing seeds the deterministic residual cancels the encircler's turns (the pursuers
# drive straight: 2-6% in evaluation) while the training episodes, with the noise, still capture 78-95% of the time
# (seed 2's final model: 23% deterministic against the 50% training evader). The policy leans on its exploration
# noise; a residual's noise is as large as the corrections it learns (pink noise held for seconds at 0.38).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_residual_normal01_75k.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 75000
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
  noise_type: normal
  noise_std: 0.1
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
    base_policy: encircle
