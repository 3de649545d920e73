# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-gs1": the pink-noise
# configuration (standard_obs_matd3_cond311_shared_short_pink.yml) with one change, half the replay ratio: one
# gradient step per vector step of 8 arenas (0.125 updates per env step) instead of two. An update costs ~14 ms
# and the 8 arenas' step ~4 ms on this CPU (the matmuls run at ~70 GFLOP/s, near one core's peak), so wall time
# follows the number of updates: this run makes ~1.4x the env steps per second (1.3-1.5x measured, evaluations
# included; ~1.8x from the update and step costs alone), and it wins on time to result if it needs fewer than
# ~1.4x the env steps. The budget is 450k env steps (constant rates and no schedule, so the
# budget does not change the trajectory) so that a run that needs more env steps can still reach the target.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_gs1.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 450000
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
  gradient_steps: 1
  action_noise: pink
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
