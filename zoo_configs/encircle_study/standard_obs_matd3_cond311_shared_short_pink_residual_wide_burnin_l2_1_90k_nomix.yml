# Encircling study (docs/experiments.md, session 19), run "standard_obs-matd3-cond311-shared-short-pink-residual-wide-burnin-l2-1-90k-nomix":
# standard_obs_matd3_cond311_shared_short_pink_residual_wide_burnin_l2_1_90k.yml (the configuration of encircle-c3-wide,
# the shipped encircle-c3 of sessions 18-19) with one change: every training arena on the Voronoi evader (evader: voronoi), none on flee. Why:
# the issue's item 4 asks for the Voronoi figures with and without the evader mixture the shipped configuration
# trains with; session 5 measured it only on a from-scratch configuration. The question: does the residual need the
# flee arenas for its flee figure (93.4-97.8% with them; its base alone 92.0%), and what do they cost on Voronoi?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_wide_burnin_l2_1_90k_nomix.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 90000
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
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi
    condition: 3+1+1
    base_policy: encircle_wall_wide
