# Encircling study (docs/benchmarks.md, "Time to result"): the pink-noise 1000-step configuration
# (standard_obs_matd3_cond311_shared_short_pink.yml) with two torch threads (`torch_threads: 2`), for one run that has
# the 2-core machine to itself; the learning configuration is unchanged. A 22k-step run (12k of them training) takes
# 45.0 s against 64.6 s with one thread (`sb3-maddpg train ... --n-timesteps 22000 --eval-freq 0`, alone).
#
#   python benchmarks/bench_time_to_result.py zoo_configs/encircle_study/standard_obs_matd3_cond311_shared_short_pink_2threads.yml --seeds 0 1 2 --runs-root runs/ttr2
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
  torch_threads: 2
  env_kwargs:
    evader_training_scale: 0.5
    max_steps: 1000
    observation: standard
    evader: voronoi+flee
    condition: 3+1+1
