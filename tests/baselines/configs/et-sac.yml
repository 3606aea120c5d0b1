# Tiny SAC for fast tests: the same keys as baselines/configs/et-sac.yml, small enough for CI.
default:
  policy: MlpPolicy
  n_timesteps: 1000
  buffer_size: 2000
  learning_starts: 100
  batch_size: 32
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch: [16, 16]
