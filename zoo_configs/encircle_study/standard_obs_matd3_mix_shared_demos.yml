# Encircling study (docs/experiments.md), run "standard_obs-matd3-mix-shared-demos": the "standard_obs-matd3-mix-shared"
# run (standard_obs_matd3_mix_shared.yml: its seeds capture 14-17% against `flee`, also with 5 of 8 training arenas
# on it; the scripted encircler captures 86%) with one change, the scripted encircler acting for the first
# 10,000 env steps instead of uniform random actions (`warmup_policy: encircle`: demonstrations, captures of both
# evaders, in the buffer before the first update), for the robustness target (>= 90% against `flee`).
#
#   sb3-maddpg train zoo_configs/encircle_study/standard_obs_matd3_mix_shared_demos.yml --seed 0 --eval-freq 37500 --eval-episodes 100
PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 225000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, n_critics=2, share_actor=True, append_agent_id=False)"
  n_envs: 8
  buffer_size: 300000
  learning_starts: 10000
  warmup_policy: encircle
  batch_size: 256
  learning_rate: 0.0001
  critic_learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  target_update_interval: 1
  train_freq: 1
  gradient_steps: 2
  action_noise: ornstein-uhlenbeck
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 2500
    observation: standard
    evader: voronoi+flee
