# Encircling study (docs/experiments.md), run "body-short": the "body" run (body.yml) with training episodes of
# 500 steps (50 s) instead of 2500; nothing else changed. At 2500 steps 8 arenas see only ~30 starts in 75k env
# steps (the data is a few long, correlated chases); at 500 steps five times as many. Timeouts are truncations
# (bootstrapped), so the value targets stay those of the unending task. Evaluations still run 2500 steps (the
# protocol's 250 s). Base: the incircle reward, the body observation, one shared actor, the shipped agents' budget
# configuration (trained_agents/train_config.yml): Table 1 except 8 arenas x 2 gradient steps per vector step
# and tau = 0.005 every update; 300k env steps; buffer 300k (the whole run).
#
#   sb3-maddpg train zoo_configs/encircle_study/body_short.yml --seed 0 --eval-freq 37500 --eval-episodes 100

PursuitEvasion-Encircle-C3-v0:
  n_timesteps: 300000
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 128]), critic_action_layer=1, share_actor=True, append_agent_id=False)"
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
  action_noise: ornstein-uhlenbeck
  normalize: false
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 500
    observation: body
