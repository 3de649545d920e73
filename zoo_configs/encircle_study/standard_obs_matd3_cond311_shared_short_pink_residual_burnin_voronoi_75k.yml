# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin-voronoi-75k":
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_75k.yml with one change, every training arena on the
# Voronoi evader (evader: voronoi instead of voronoi+flee). Why: after the burn-in the residual collapses to
# cancelling its base (the pursuers drive straight) in every variant tried, and driving straight at an evader that
# runs away (`flee`, half the arenas) or is slower (conditions 1 and 2) may be what the shared actor is pulled to
# by the other half of its training arenas; the evaluation is on the Voronoi evader alone.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin_voronoi_75k.yml --seed 1 --eval-freq 5000 --eval-episodes 50 --eval-condition 3 1 2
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
    evader: voronoi
    condition: 3+1+1
    base_policy: encircle
