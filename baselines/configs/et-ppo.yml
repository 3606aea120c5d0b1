# ET-PPO (SPEC §8): Stable-Baselines3's PPO on the event-triggered env.
# Layout of RL Baselines3 Zoo: one block per env id; ids without a block use `default`.
# The paper gives no hyperparameters: these are SB3's PPO defaults, written out so the run records them.
# PPO costs little CPU (about 1,900 steps/s on this machine with 64x64 networks), so nothing is shrunk.
# Read with yaml.safe_load (baselines/config.py); nothing is eval()-ed.
default: &default
  policy: MlpPolicy
  # rl-zoo3 only (baselines.train builds its own Monitor, with is_success): the Monitor CSV gets is_success, which
  # python -m auvbench.evaluate --logs needs, and the layout seed of each episode. reset_keywords is given as a
  # list because SB3's Monitor adds it to info_keywords.
  monitor_kwargs:
    reset_keywords: []
    info_keywords: [is_success, layout_seed]
  # Upper bound of the paper protocol (500 episodes x at most 300 steps); baselines.train stops at the
  # episode budget first. rl-zoo3 reads this key as the timestep budget.
  n_timesteps: 150000
  learning_rate: 3.0e-4
  # n_envs (absent: 1, one gym.make env, as the reference runs): envs stepped together, by baselines.train as
  # auvbench.sb3.make_vec_env in one process (its episode records in the run's one monitor.csv), by rl-zoo3 as its
  # vector env. n_steps counts per env: keep n_steps x n_envs = 2048 for the same rollouts per sample.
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
    net_arch: [64, 64]

auvbench/SingleObstacle-v0:
  <<: *default
auvbench/MultiObstacle-v0:
  <<: *default
auvbench/DynamicObstacle-v0:
  <<: *default
auvbench/RandomStatic-v0:
  <<: *default
auvbench/RandomDynamic-v0:
  <<: *default
