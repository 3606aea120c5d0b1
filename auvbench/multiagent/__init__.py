"""The multi-agent view of auvbench (SPEC §6): PettingZoo parallel and AEC envs over the single-agent worlds.

>>> from auvbench.multiagent import parallel_env, scripted_obstacle_policy
>>> env = parallel_env("DynamicObstacle-v0", n_auvs=1)
>>> observations, infos = env.reset(seed=0)
>>> env.agents
['auv_0', 'obstacle_0', 'obstacle_1']
"""

from auvbench.multiagent.obstacles import ScriptedObstaclePolicy, scripted_obstacle_policy
from auvbench.multiagent.parallel import AUVParallelEnv, env, parallel_env
from auvbench.multiagent.routes import AUV_RADIUS, MAX_AUVS, auv_layouts, routes

__all__ = [
    "AUV_RADIUS",
    "MAX_AUVS",
    "AUVParallelEnv",
    "ScriptedObstaclePolicy",
    "auv_layouts",
    "env",
    "parallel_env",
    "routes",
    "scripted_obstacle_policy",
]
