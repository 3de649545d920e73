# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin15k-110k":
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_75k.yml with one change, the critics' burn-in three
# times as long (critic_burn_in: 15000 gradient steps, to env step 70k) and the budget extended by the same 40k env
# steps (n_timesteps: 110000). Why: with the 5,000-step burn-in the residual passes through 96-100% in condition 3
# at 37.5k in 3 of 4 seeds and then collapses, while the critics' mean Q is still falling (-57 at 31k, -77 at 37k,
# -154 at 72k with gamma 0.99 and tau 0.005): the actor starts on a critic a third of the way to its values.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin15k_110k.yml --seed 1 --eval-freq 5000 --eval-episodes 50 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 110000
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
  critic_burn_in: 15000
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
