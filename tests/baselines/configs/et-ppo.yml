# Tiny PPO for fast tests: the same keys as baselines/configs/et-ppo.yml, small enough for CI.
default:
  policy: MlpPolicy
  n_timesteps: 1000
  n_steps: 128
  batch_size: 32
  n_epochs: 2
  policy_kwargs:
    net_arch: [16, 16]
