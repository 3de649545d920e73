# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin-75k":
# standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml (the residual on the deadbeat `encircle`) with one
# change, the critics learn alone for their first 5,000 gradient steps (critic_burn_in: 5000, residual policy
# learning's burn-in; env steps 10k-30k with 8 arenas and 2 gradient steps per vector step). Why: seeds 2-4 of the
# residual fail from their first evaluation (12.5k env steps, 625 updates): the residual learns to cancel its base
# while the critic is still untrained; the seeds that learn do so by 37.5k.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin_75k.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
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
  action_noise: pink
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  critic_burn_in: 5000
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
