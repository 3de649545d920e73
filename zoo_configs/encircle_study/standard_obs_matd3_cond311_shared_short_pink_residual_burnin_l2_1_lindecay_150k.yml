# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-burnin-l2-1-lindecay-150k":
# standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_75k.yml run to 150k (as its seeds 0-5 were, resumed)
# with one change, the actors' step size decays linearly from 1e-4 to 0 over the 150k env steps
# (learning_rate: lin_0.0001; the critics' stays 3e-4). Why: with a constant step size all six seeds learn and hold
# near the goal, but condition 3 keeps oscillating at 80-100% of 50 episodes between evaluations up to 150k (the
# 150k checkpoints of seeds 0-3: 91.4 / 85.8 / 91.0 / 99.6% over 500 episodes) while its time keeps falling; a
# decaying actor step should let each seed settle where it is late in training instead of wandering.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_burnin_l2_1_lindecay_150k.yml --seed 0 --eval-freq 5000 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 150000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False)"
  n_envs: 8
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  learning_rate: lin_0.0001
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
    base_policy: encircle
