# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-l2": the residual
# policy on the scripted encircler (standard_obs_matd3_cond311_shared_short_pink_residual.yml) with one change, an L2
# penalty on the residual in the actor's loss (`action_l2: 10`: the actor minimises -Q + 10 mean(a^2), which pulls
# the turns towards the encircler's; TD3+BC's behaviour term at a weaker weight, Fujimoto & Gu 2021, with |Q| ~ 50-250
# here), on a 150k env-step budget (nothing depends on the budget: the first 150k steps of a 300k run). Why: of four
# seeds of the residual policy two learn (C3 99-100% at 37.5k) and two never pass 5% after 12.5k: the residual grows
# to cancel the encircler's turns (84% of the good policy's residuals oppose the base's sign), and in the failing
# seeds it overrides it.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_l2.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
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
  action_l2: 10.0
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
