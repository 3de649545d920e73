# Encircling study (docs/experiments.md, session 19), run "standard_obs-matd3-cond311-shared-short-pink-residual-pinned-burnin-l2-1-90k"; shipped as trained_agents/encircle-c3 (seed 1):
# standard_obs_matd3_cond311_shared_short_pink_residual_wide_burnin_l2_1_90k.yml (the configuration of encircle-c3-wide,
# the shipped encircle-c3 of sessions 18-19) with one change, the base: encircle_wall_pinned (encircle_wall_wide that also closes in on an evader
# pinned against the wall). Why: the encirclers never capture the static evader, which runs straight into the wall and
# stays there (encircle_wall_wide 17.4%, the shipped residual 17.0%); encircle_wall_pinned captures it in 100% and is
# encircle_wall_wide exactly on every Voronoi episode of the protocol. The question: does the residual on it keep the
# shipped configuration's figures and add the static evader?
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_pinned_burnin_l2_1_90k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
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
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle_wall_pinned
