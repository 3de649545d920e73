# Encircling study (docs/experiments.md), run "standard_obs-matd3-cond311-shared-short-pink-residual": the pink-noise
# 1000-step configuration (standard_obs_matd3_cond311_shared_short_pink.yml) with one change, a residual policy on
# the scripted encircler (`base_policy: encircle`: each pursuer turns at clip(encircle(poses) + action, -1, 1);
# Silver et al. 2018, "Residual Policy Learning"; Johannink et al., ICRA 2019). Why: the scripted encircler
# captures 100% in conditions 1 and 2 and 86% against `flee` (where every learned agent stays at 14-46%), but 51.6%
# in condition 3; the learned agents capture 100% in condition 3 and miss conditions 1 and `flee`. A zero residual
# is the encircler, so the actor starts from its behaviour and learns corrections.
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_residual.yml --seed 0 --eval-freq 37500 --eval-episodes 100 --eval-condition 3 1 2
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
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
