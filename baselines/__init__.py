"""Reference baselines of SPEC §8: ET-PPO, ET-SAC, ET-SAC-PER and ET-SAC-ERE on Stable-Baselines3.

Not part of the auvbench library: ``python -m baselines.train`` trains one run and
``python -m baselines.sweep`` runs the paper protocol (methods × scenarios × seeds).
"""
