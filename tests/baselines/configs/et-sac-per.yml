# Tiny SAC-PER for fast tests: the same keys as baselines/configs/et-sac-per.yml, small enough for CI.
default:
  policy: MlpPolicy
  n_timesteps: 1000
  buffer_size: 2000
  learning_starts: 100
  batch_size: 32
  policy_kwargs:
    net_arch: [16, 16]
  replay_buffer_kwargs:
    alpha: 0.6
    beta0: 0.4
