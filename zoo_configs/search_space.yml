# A search space for `python -m sb3_maddpg.zoo train --optimize --search-space zoo_configs/search_space.yml`:
# each entry replaces that parameter's range in sb3_maddpg.sweeps.DEFAULT_SEARCH_SPACE (the others keep theirs).
# A range is {low, high[, log]}, a categorical parameter {choices: [...]}; one choice (or low == high) fixes it.
# This one keeps the networks of quick.yml and searches the learning dynamics (docs/sweeps.md runs it).
learning_rate: {low: 3.0e-5, high: 1.0e-3, log: true}
critic_learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true}
tau: {low: 1.0e-3, high: 0.02, log: true}
target_update_interval: {choices: [1, 10]}
batch_size: {choices: [128, 256]}
train_freq: {low: 1, high: 2}
gradient_steps: {low: 1, high: 2}
noise: {choices: [paper-ou, normal]}
noise_std: {low: 0.1, high: 0.4}
actor_layers: {choices: ["64-64"]}
critic_layers: {choices: ["256-128"]}
share_actor: {choices: [false, true]}
share_critic: {choices: [false]}
