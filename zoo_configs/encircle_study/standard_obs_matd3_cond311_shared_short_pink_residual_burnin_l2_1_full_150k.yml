# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin-l2-1-full-150k":
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_75k.yml run to 150k (as its seeds 0-5 were) with
# one change, the training evader at full strength (evader_training_scale: 1.0, the paper's 3.3 curriculum off), as
# the protocol evaluates. Why: the six seeds at 0.5 learn and hold, but condition 3's time plateaus at 36-50 s
# (item 3 asks <= 40 s) while the soft scripted encircler captures the full-strength evader in 18 s: against an
# evader that turns at half the rate a lax encirclement still captures fast, so nothing in training prices the
# full-strength evader's long escapes. Session 15 tried full strength without the burn-in and the penalty
# (_pink_residual_full_75k): it collapsed as at 0.5, which the burn-in and the penalty now prevent.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_full_150k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 150000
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
  action_l2: 1.0
  normalize: false
  env_kwargs:
    evader_training_scale: 1.0
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
