"""Every baselines test trains on one torch thread: two threads on two shared cores run 10–20× slower."""

import torch

torch.set_num_threads(1)
