algo: et-sac-ere
algorithm_class: ERESAC
scenario: auvbench/RandomDynamic-v3
seed: 9
episodes: null
timesteps: 150000
max_episode_steps: 500
checkpoint_every: 50
env_kwargs:
  observation: blind
hyperparameters:
  policy: MlpPolicy
  n_timesteps: 150000
  learning_rate: 0.0003
  buffer_size: 150000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  ent_coef: auto
  policy_kwargs:
    net_arch:
    - 64
    - 64
  train_freq:
  - 1
  - episode
  gradient_steps: -1
  replay_buffer_kwargs:
    eta0: 0.996
    eta1: 1.0
    c_min: 5000
torch_threads: 1
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  numpy: 2.4.6
  auvbench: 0.4.0
