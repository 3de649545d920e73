# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-residual-soft-l2-1-normal01-75k":
# standard_obs_matd3_cond311_shared_short_pink_residual_soft_l2_1_75k.yml with one change, Gaussian exploration noise
# of standard deviation 0.1 instead of pink noise at 0.38. Why: the soft base's turns are small (proportional to the
# heading error), so noise at 0.38 swamps them: its training episodes capture 88-96% against the half-strength
# evader where the deterministic base captures 100% against the full one, and what the residual learns there
# does not carry to the deterministic evaluation.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_residual_soft_l2_1_normal01_75k.yml --seed 0 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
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
  action_l2: 1.0
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle_soft
