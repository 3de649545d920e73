# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual-obsbase-75k": the
# 75k residual configuration (standard_obs_matd3_cond311_shared_short_pink_residual_75k.yml) with one change, each
# pursuer's observation ends with its base turn (`observe_base: true`, docs/environment.md; Silver et al. 2018 give
# the residual the base's action as input). Why: in the failing seeds the residual saturates against the encircler's
# turns (94% of the opposite sign, |a| = 1: the pursuers drive straight). The critic sees the residual, not the turn
# it gives, and the turn depends on the encircler's slot geometry, which it must rebuild from the observations; with
# every pursuer's base turn in its input it sees what an action does.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual_obsbase_75k.yml --seed 2 --eval-freq 12500 --eval-episodes 100 --eval-condition 3 1 2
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
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
    base_policy: encircle
    observe_base: true
