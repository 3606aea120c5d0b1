algo: et-ppo
algorithm_class: PPO
scenario: auvbench/RandomDynamic-v3
seed: 9
episodes: null
timesteps: 150000
max_episode_steps: 500
checkpoint_every: 50
env_kwargs: {}
hyperparameters:
  policy: MlpPolicy
  n_timesteps: 150000
  learning_rate: 0.0003
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
    - 64
    - 64
torch_threads: 1
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
  auvbench: 0.4.0
