# ET-SAC-ERE (SPEC §8): SAC with Emphasizing Recent Experience sampling (baselines/ere.py, Wang & Ross 2019).
# Same SAC hyperparameters as et-sac.yml, so the comparison isolates the replay scheme.
# Read with yaml.safe_load (baselines/config.py); nothing is eval()-ed there (rl-zoo3 evaluates replay_buffer_class).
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
  # Holds a whole run, so no transition is ever evicted (and ERE's N is "everything so far").
  buffer_size: 150000
  # SB3's 100 is a third of one episode; 1000 random steps cover about 3-8 episodes of 130-300 steps.
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  ent_coef: auto
  policy_kwargs:
    # CPU budget (docs/baselines.md): on this 2-core machine SB3 SAC does about 78 steps/s with
    # 256x256 networks and about 170-190 with 64x64 on one torch thread, and the protocol is 27 SAC
    # runs of up to 150k steps each. The observation has 6 inputs and the action 1, so 64x64 is ample.
    net_arch: [64, 64]
  # ERE: K updates after each episode of K steps (the same number of updates as et-sac's 1 per step).
  train_freq: [1, episode]
  gradient_steps: -1
  # rl-zoo3 only (baselines.train's ERESAC sets both itself): rl-zoo3's --algo sac builds stock SAC with the
  # method's buffer (rl-zoo3 eval()s this string in its exp_manager, where importlib is imported; baselines.config
  # only compares the text), and the callback, which rl-zoo3 imports by path, makes that SAC train as the method
  # (baselines/zoo.py).
  replay_buffer_class: "importlib.import_module('baselines.ere').EREReplayBuffer"
  callback: baselines.zoo.ERETraining
  # SPEC §8: eta annealed 0.996 -> 1 over training, c_min 5000.
  replay_buffer_kwargs:
    eta0: 0.996
    eta1: 1.0
    c_min: 5000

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
