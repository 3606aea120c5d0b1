"""Moving obstacles as agents (SPEC §6): their spaces, their observation, their action, the scripted policy.

Action: the obstacle's velocity in the world frame, ``[v_x, v_y]`` in m/s, ``Box(-bound, bound, (2,), float32)``
(float32 like every space of the env, so wrappers that pad agents to one space, SuperSuit's, accept it; the env
reads any float action as float64, and the scripted policy gives float64 velocities so it moves the obstacles
exactly as the single-agent env does).
The vector is clipped to the obstacle's own maximum speed (its scripted ``motion.speed``) by norm, keeping its
direction; a NaN or infinite component raises ValueError naming the agent.

Observation (``float32``, world frame, SI units; the scripted policy reads the exact float64 state from the env):

| index | observation | unit | bounds |
|-------|-------------|------|--------|
| 0, 1 | own position x, y | m | the arena grown by the farthest an obstacle can travel in an episode |
| 2, 3 | own velocity v_x, v_y of the last step | m/s | the action bound |
| 4 + 4i, 5 + 4i | position x, y of AUV i | m | the arena (clipped: an AUV leaves it only on its last step) |
| 6 + 4i | heading psi of AUV i | rad | [-pi, pi] |
| 7 + 4i | 1 while AUV i is an agent, 0 once it has finished | - | {0, 1} |
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from auvbench.dynamics import VehicleState
from auvbench.scenarios.spec import Arena, Motion
from auvbench.world import scripted_obstacle_velocity

OWN_SIZE = 4  # x, y, v_x, v_y
AUV_SIZE = 4  # x, y, psi, active
SPEED_TOLERANCE = 1e-9  # relative: the rounding of the scripted motion's speed is let through unclipped


def action_space(bound: float) -> spaces.Box:
    """Velocity ``[v_x, v_y]`` in m/s with each component in ``[-bound, bound]``."""
    return spaces.Box(low=-bound, high=bound, shape=(2,), dtype=np.float32)


def observation_space(bound: float, arena: Arena, reach: float, n_auvs: int) -> spaces.Box:
    """Bounds of :func:`observation`; ``reach`` (m) is the farthest the obstacle can travel in an episode."""
    own_low = [arena.x_min - reach, arena.y_min - reach, -bound, -bound]
    own_high = [arena.x_max + reach, arena.y_max + reach, bound, bound]
    auv_low = [arena.x_min, arena.y_min, -math.pi, 0.0]
    auv_high = [arena.x_max, arena.y_max, math.pi, 1.0]
    low = np.array(own_low + auv_low * n_auvs, dtype=np.float32)
    high = np.array(own_high + auv_high * n_auvs, dtype=np.float32)
    return spaces.Box(low=low, high=high, dtype=np.float32)


def observation(
    space: spaces.Box,
    position: tuple[float, float],
    velocity: tuple[float, float],
    vehicles: Sequence[VehicleState],
    active: Sequence[bool],
) -> np.ndarray:
    """The obstacle's own state and every AUV's pose and activity, clipped to ``space`` (float32)."""
    values = [position[0], position[1], velocity[0], velocity[1]]
    for vehicle, is_active in zip(vehicles, active):
        values.extend((vehicle.x, vehicle.y, vehicle.psi, 1.0 if is_active else 0.0))
    return np.clip(np.array(values, dtype=np.float32), space.low, space.high)


def velocity_from_action(agent: str, action: Any, speed: float) -> tuple[float, float]:
    """The action as a velocity (m/s) whose norm is at most ``speed``; the direction is kept."""
    values = np.asarray(action, dtype=np.float64).reshape(-1)
    if values.shape != (2,):
        raise ValueError(f"action of {agent} must be a velocity [v_x, v_y], got shape {np.shape(action)}: {action!r}")
    vx, vy = float(values[0]), float(values[1])
    if not (math.isfinite(vx) and math.isfinite(vy)):
        raise ValueError(f"action of {agent} (velocity, m/s) must be finite, got {action!r}")
    norm = math.hypot(vx, vy)
    if norm > speed * (1.0 + SPEED_TOLERANCE):
        vx, vy = vx * speed / norm, vy * speed / norm
    return vx, vy


class ScriptedObstaclePolicy:
    """The scenario's back-and-forth motion as a policy ``policy(agent, observation) -> velocity``.

    Reads the obstacle's exact position and last velocity and its motion segment from the env (the patrol route a
    script is given; the float32 observation is not read), so that stepping the env with it reproduces the
    scripted scenario exactly (:func:`auvbench.world.scripted_obstacle_velocity`). Its velocities are float64.
    """

    def __init__(self, env: Any) -> None:
        self.env = env.unwrapped

    def __call__(self, agent: str, observation: np.ndarray) -> np.ndarray:
        motion: Motion = self.env.obstacle_motion(agent)
        position, velocity = self.env.obstacle_state(agent)
        return np.array(scripted_obstacle_velocity(motion, position, velocity, self.env.dt), dtype=np.float64)


def scripted_obstacle_policy(env: Any) -> ScriptedObstaclePolicy:
    """The scripted policy of the obstacle agents of ``env`` (parallel or AEC view of auvbench.multiagent)."""
    return ScriptedObstaclePolicy(env)
