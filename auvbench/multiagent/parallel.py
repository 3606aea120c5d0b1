"""The PettingZoo view of auvbench (SPEC §6): :class:`AUVParallelEnv`, ``parallel_env`` and the AEC ``env``."""

from __future__ import annotations

import copy
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from auvbench.env import AUVEnv, rudder_fraction, step_info
from auvbench.multiagent import obstacles
from auvbench.multiagent.routes import auv_layouts
from auvbench.reward import TERM_NAMES, reward_terms, total_reward
from auvbench.scenarios import TRAIN_SEEDS, Motion, RandomLayoutConfig, Scenario, ScenarioSpec
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig
from auvbench.world import World


class AUVParallelEnv(ParallelEnv):
    """
    ## Description
    The worlds of :class:`~auvbench.env.AUVEnv` as a PettingZoo ``ParallelEnv``: one or more AUVs (``auv_0``, ...)
    and, by default, one agent per moving obstacle (``obstacle_0``, ... in the scenario's obstacle order) whose action
    is its velocity. The physics, perception and reward are the single-agent env's own (:class:`~auvbench.world.World`,
    :mod:`auvbench.observations`, :mod:`auvbench.reward`): each AUV runs in its own world, which holds the scenario's
    obstacles and the other AUVs as obstacles of radius 0.8 m (:mod:`auvbench.multiagent.routes`). Driving the
    obstacle agents with :func:`~auvbench.multiagent.scripted_obstacle_policy` and ``auv_0`` with the actions of a
    Gymnasium episode reproduces that episode exactly (observations, rewards, terminations, truncations, infos).

    ## Agents
    ``possible_agents`` is fixed per scenario: ``auv_0 .. auv_{n_auvs-1}``, then ``obstacle_0 .. obstacle_{m-1}``
    with ``m`` the number of moving obstacles of a fixed scenario, or the most moving obstacles a layout of a random
    family can hold: ``n_movers`` for the barrier families (v1 to v3: 1 for RandomDynamic and RandomDynamicHard, 0
    for the static ones; every layout has exactly that many, so ``agents`` starts as ``possible_agents``), the
    largest obstacle count (6, each of which may move) for RandomDynamic-v0 and RandomDynamicHard-v0. ``obstacle_k``
    is the layout's k-th moving obstacle in obstacle order (``info["obstacle_index"]`` gives its index among all
    the obstacles). A v0 layout with fewer moving obstacles starts with the first ones only; the others never enter
    ``agents`` (PettingZoo allows ``agents`` to be a subset of ``possible_agents``). Static obstacles are never
    agents. With ``obstacle_agents=False`` the moving obstacles stay scripted inside the env and only the AUVs are
    agents.

    ## Action Space
    AUVs: the single-agent action, ``Box(-1, 1, (1,), float32)`` (rudder command / delta_max). Obstacles:
    ``Box(-b, b, (2,), float32)``, the velocity ``[v_x, v_y]`` in m/s, clipped by norm to the obstacle's own speed;
    ``b`` is that speed for a fixed scenario and the family's top speed for the random ones (0.8 m/s for v0; the
    movers' 0.5 m/s for RandomDynamic-v1 to -v3, 0.4 m/s for RandomDynamicHard-v1 to -v3).

    ## Observation Space
    AUVs: the single-agent observation (``observation=`` mode; the other AUVs enter the obstacle slots like any
    obstacle). Obstacles: ``float32``, own position and velocity, then each AUV's position, heading and an
    active flag (table in :mod:`auvbench.multiagent.obstacles`).

    ## Rewards
    AUVs: Eq. 10-16 as in the single-agent env, with the other AUVs as obstacles (a collision between two AUVs is a
    collision for both). Obstacles: 0 (an adversarial or cooperative objective is a wrapper's job; every AUV's
    ``info["reward_terms"]`` holds its terms).

    ## Starting State
    ``auv_0`` starts on the scenario's route; with ``n_auvs`` 2 or 3, ``auv_1`` and ``auv_2`` fly that route rotated
    by +45 and -45 deg about its midpoint (fixed scenarios only). Random layouts are drawn as in the single-agent env.

    ## Episode End
    An AUV terminates on its own success, collision or leaving the arena and leaves ``agents``; its hull then stays
    where it stopped, still an obstacle for the others. The obstacle agents terminate when no AUV is left. Every
    agent is truncated after the scenario's ``max_episode_steps`` (300; 400 on the v1 and v2 random ids, 500 on v3).

    ## Arguments
    ```python
    from auvbench.multiagent import parallel_env
    env = parallel_env("DynamicObstacle-v0", n_auvs=1, obstacle_agents=True, render_mode=None, **auv_env_kwargs)
    ```
    * `scenario`: a registered scenario name (or a :class:`~auvbench.scenarios.Scenario`).
    * `n_auvs`: 1 to 3 (2 and 3 need a fixed scenario: random layouts only keep the scenario's own route clear).
    * `obstacle_agents`: moving obstacles as agents (default) or scripted inside the env.
    * every keyword of :class:`~auvbench.env.AUVEnv` (`dynamics`, `observation`, `reward`, `sensor_range`, ...).

    ## Version History
    * v0: initial release (auvbench 0.1.0).
    * fix (after auvbench 0.4.0): on the barrier families (v1 to v3) ``possible_agents`` holds one obstacle agent per
      mover (``n_movers``); it held one per obstacle of the largest layout (27 on RandomDynamic-v3), of which only
      ``obstacle_0`` ever entered an episode, and SuperSuit's vector env failed at reset with "environment has
      agent death". Episodes (agents, spaces, steps) are unchanged, and so is every v0 and fixed scenario.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 2,
        "name": "auvbench_v0",
    }

    def __init__(
        self,
        scenario: str | Scenario = "DynamicObstacle",
        *,
        n_auvs: int = 1,
        obstacle_agents: bool = True,
        render_mode: str | None = None,
        **auv_env_kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self._single = AUVEnv(scenario, **auv_env_kwargs)  # holds the configuration; never stepped
        self.scenario = self._single.scenario
        if self.scenario.randomised and n_auvs != 1:
            raise ValueError(
                f"n_auvs must be 1 on the random scenario {self.scenario.versioned_name}, got {n_auvs!r}: its layouts "
                "keep only the scenario's own route clear of obstacles"
            )
        self.n_auvs = n_auvs
        self.obstacle_agents = bool(obstacle_agents)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "name": f"auvbench_{self.scenario.name}_v{self.scenario.version}"}
        layout = self._single.layout
        auv_layouts(layout, n_auvs)  # validates n_auvs and the routes of a fixed scenario now
        self.dt = layout.dt
        self.max_episode_steps = layout.max_episode_steps
        self._auv_names = [f"auv_{i}" for i in range(n_auvs)]
        bounds = _obstacle_speed_bounds(self.scenario, layout) if self.obstacle_agents else []
        self._obstacle_names = [f"obstacle_{k}" for k in range(len(bounds))]
        self.possible_agents = self._auv_names + self._obstacle_names
        self._observation_spaces: dict[str, gym.spaces.Space] = {
            name: copy.deepcopy(self._single.observation_space) for name in self._auv_names
        }
        self._action_spaces: dict[str, gym.spaces.Space] = {
            name: copy.deepcopy(self._single.action_space) for name in self._auv_names
        }
        for name, bound in zip(self._obstacle_names, bounds):
            reach = bound * layout.dt * layout.max_episode_steps
            self._observation_spaces[name] = obstacles.observation_space(bound, layout.arena, reach, n_auvs)
            self._action_spaces[name] = obstacles.action_space(bound)
        self._np_random: np.random.Generator | None = None
        self.agents: list[str] = []
        self.layout_seed = 0
        self._layout = layout
        self._obstacle_index: dict[str, int] = {}
        self._obstacle_speed: dict[str, float] = {}
        self._active: list[bool] = []
        self._steps = 0
        self.worlds: list[World] = []
        self.trails: list[list[tuple[float, float]]] = []
        self._renderer: Any = None

    def observation_space(self, agent: str) -> gym.spaces.Space:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> gym.spaces.Space:
        return self._action_spaces[agent]

    @property
    def np_random(self) -> np.random.Generator:
        """The env's generator (layout draws and sensor noise), seeded by ``reset(seed=...)`` as in Gymnasium."""
        if self._np_random is None:
            self._np_random, _ = seeding.np_random()
        return self._np_random

    @property
    def layout(self) -> ScenarioSpec:
        """The scenario layout of the episode (``auv_0``'s route, without the other AUVs)."""
        return self._layout

    def obstacle_motion(self, agent: str) -> Motion:
        """The scripted motion segment of obstacle agent ``agent`` in the current layout."""
        if agent not in self._obstacle_index:
            raise KeyError(f"{agent!r} is not an obstacle agent of this episode; they are {list(self._obstacle_index)}")
        motion = self._layout.obstacles[self._obstacle_index[agent]].motion
        assert motion is not None
        return motion

    def obstacle_state(self, agent: str) -> tuple[tuple[float, float], tuple[float, float]]:
        """Obstacle agent ``agent``'s exact position (m) and last velocity (m/s), as float64 (its observation
        holds them as float32)."""
        if agent not in self._obstacle_index:
            raise KeyError(f"{agent!r} is not an obstacle agent of this episode; they are {list(self._obstacle_index)}")
        index = self._obstacle_index[agent]
        world = self.worlds[0]
        return world.obstacle_positions[index], world.obstacle_velocities[index]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode; the seed and ``options["layout_seed"]`` act as in :meth:`AUVEnv.reset`."""
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
        if self.scenario.randomised:
            if options and "layout_seed" in options:
                self.layout_seed = int(options["layout_seed"])
            elif seed is not None:
                self.layout_seed = int(seed)
            else:
                self.layout_seed = int(self.np_random.integers(TRAIN_SEEDS.start, TRAIN_SEEDS.stop))
        self._layout = self._single.layout_for_seed(self.layout_seed)
        self.worlds = [World(layout, self._single.model) for layout in auv_layouts(self._layout, self.n_auvs)]
        moving = [i for i, o in enumerate(self._layout.obstacles) if o.motion is not None]
        if self.obstacle_agents and len(moving) > len(self._obstacle_names):
            raise RuntimeError(
                f"layout {self.layout_seed} of {self.scenario.versioned_name} has {len(moving)} moving obstacles, "
                f"more than its {len(self._obstacle_names)} obstacle agents"
            )
        self._obstacle_index = dict(zip(self._obstacle_names, moving)) if self.obstacle_agents else {}
        self._obstacle_speed = {
            name: self._layout.obstacles[index].motion.speed  # type: ignore[union-attr]
            for name, index in self._obstacle_index.items()
        }
        self._active = [True] * self.n_auvs
        self._steps = 0
        self.trails = [[(w.vehicle.x, w.vehicle.y)] for w in self.worlds]
        self.agents = self._auv_names + list(self._obstacle_index)
        observations = {name: self._single.observation_type.observe(w, self.np_random) for name, w in self._auvs()}
        observations.update(self._obstacle_observations())
        infos = {name: step_info(w, dict.fromkeys(TERM_NAMES, 0.0), self.layout_seed) for name, w in self._auvs()}
        infos.update(self._obstacle_infos())
        if self.render_mode == "human":
            self.render()
        return observations, infos

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One control step of every agent in ``agents``; each needs an action in ``actions`` (actions of agents
        that have finished are ignored, names that are no agent's raise ValueError)."""
        missing = [agent for agent in self.agents if agent not in actions]
        if missing:
            raise ValueError(f"actions must hold one action per live agent; missing {missing}")
        unknown = [agent for agent in actions if agent not in self._observation_spaces]
        if unknown:
            raise ValueError(f"actions name unknown agents {unknown}; possible agents are {self.possible_agents}")
        live = list(self.agents)
        delta_max = self._single.model.delta_max
        commands = {i: rudder_fraction(actions[name]) * delta_max for name, i in self._live_auvs()}
        velocities = self._obstacle_velocities(actions)
        before = [(w.vehicle.x, w.vehicle.y) for w in self.worlds]
        for i, command in commands.items():
            self.worlds[i].advance_vehicle(command)
        self._place_vehicles(velocities, before)
        self._steps += 1
        truncated = self._steps >= self.max_episode_steps
        observations, rewards, terminations, infos = {}, {}, {}, {}
        for name, i in self._live_auvs():
            world = self.worlds[i]
            events = world.update_events()
            terms = reward_terms(self._single.reward_config, world)
            terminated = events.collision or events.success or events.out_of_bounds
            self.trails[i].append((world.vehicle.x, world.vehicle.y))
            info = step_info(world, terms, self.layout_seed)
            if terminated or truncated:
                info["min_distance"] = np.array(world.min_distances, dtype=np.float64)
                info["min_clearance"] = np.array(world.min_clearances, dtype=np.float64)
            observations[name] = self._single.observation_type.observe(world, self.np_random)
            rewards[name], terminations[name], infos[name] = total_reward(terms), terminated, info
            self._active[i] = not terminated
        no_auv_left = not any(self._active)
        for name in live:
            if name in self._obstacle_index:
                rewards[name], terminations[name] = 0.0, no_auv_left
        observations.update(self._obstacle_observations())
        infos.update(self._obstacle_infos())
        truncations = dict.fromkeys(live, truncated)
        self.agents = [a for a in live if not (terminations[a] or truncations[a])]
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def _auvs(self) -> list[tuple[str, World]]:
        return list(zip(self._auv_names, self.worlds))

    def _live_auvs(self) -> list[tuple[str, int]]:
        return [(name, i) for i, name in enumerate(self._auv_names) if self._active[i]]

    def _obstacle_velocities(self, actions: dict[str, Any]) -> list[tuple[float, float]]:
        """Velocities (m/s) of the scenario's obstacles for this step: the agents' (clipped), or the scripted ones."""
        if not self.obstacle_agents:
            return self.worlds[0].scripted_velocities()[: len(self._layout.obstacles)]
        velocities = [(0.0, 0.0)] * len(self._layout.obstacles)
        for name, index in self._obstacle_index.items():
            velocities[index] = obstacles.velocity_from_action(name, actions[name], self._obstacle_speed[name])
        return velocities

    def _place_vehicles(self, velocities: list[tuple[float, float]], before: list[tuple[float, float]]) -> None:
        """Move every world's obstacles and put the other AUVs, as obstacles, where their vehicles now are."""
        after = [(w.vehicle.x, w.vehicle.y) for w in self.worlds]
        hull_velocities = [((a[0] - b[0]) / self.dt, (a[1] - b[1]) / self.dt) for a, b in zip(after, before)]
        first_hull = len(velocities)
        for i, world in enumerate(self.worlds):
            others = [j for j in range(self.n_auvs) if j != i]
            world.move_obstacles(
                velocities + [hull_velocities[j] for j in others],
                placed={first_hull + k: after[j] for k, j in enumerate(others)},
            )

    def _obstacle_observations(self) -> dict[str, np.ndarray]:
        world = self.worlds[0]
        vehicles = [w.vehicle for w in self.worlds]
        return {
            name: obstacles.observation(
                self._observation_spaces[name],
                world.obstacle_positions[index],
                world.obstacle_velocities[index],
                vehicles,
                self._active,
            )
            for name, index in self._obstacle_index.items()
        }

    def _obstacle_infos(self) -> dict[str, dict[str, Any]]:
        return {
            name: {"obstacle_index": index, "speed": self._obstacle_speed[name]}
            for name, index in self._obstacle_index.items()
        }

    def render(self) -> np.ndarray | None:
        """Top-down view of ``auv_0``'s world: the other AUVs are drawn as the obstacles it sees."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'.")
            return None
        if self._renderer is None:
            from auvbench.render import TopDownRenderer

            self._renderer = TopDownRenderer(self.render_mode)
        return self._renderer.render(self.worlds[0].layout, self.worlds[0], self.trails[0])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _obstacle_speed_bounds(scenario: Scenario, layout: ScenarioSpec) -> list[float]:
    """Action bound (m/s) of each obstacle agent: the speed of each moving obstacle of a fixed scenario, or, for a
    random family, its top speed for as many agents as a layout of the family can hold moving obstacles."""
    if scenario.random is None:
        return [o.motion.speed for o in layout.obstacles if o.motion is not None]
    config = scenario.random
    return [config.speed[1]] * _most_moving_obstacles(config)


def _most_moving_obstacles(config: RandomLayoutConfig | BarrierLayoutConfig) -> int:
    """The most moving obstacles a layout of a random family can hold: a barrier family's ``n_movers`` (v1 to v3:
    every layout has exactly that many, after its walls and plugs), or, for a v0 family whose obstacles move at
    all, its largest obstacle count (each obstacle moves with ``moving_probability``, so all of them can)."""
    if isinstance(config, BarrierLayoutConfig):
        return config.n_movers
    return config.n_obstacles[1] if config.moving_probability > 0.0 else 0


def parallel_env(scenario: str | Scenario = "DynamicObstacle", **kwargs: Any) -> AUVParallelEnv:
    """The PettingZoo ``ParallelEnv`` of ``scenario`` (keywords of :class:`AUVParallelEnv`)."""
    return AUVParallelEnv(scenario, **kwargs)


def env(scenario: str | Scenario = "DynamicObstacle", **kwargs: Any) -> AECEnv:
    """The PettingZoo AEC env of ``scenario``, PettingZoo's ``parallel_to_aec`` of :func:`parallel_env`."""
    return parallel_to_aec(parallel_env(scenario, **kwargs))
