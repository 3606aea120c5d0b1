"""auvbench: a Gymnasium/PettingZoo benchmark for RL of AUV obstacle avoidance.

Importing the package registers every scenario as ``auvbench/<Scenario>-v<version>``; it prints nothing
and imports no torch.
"""

from auvbench.registration import register_envs

__version__ = "0.4.0"

register_envs()

__all__ = ["__version__", "register_envs"]
