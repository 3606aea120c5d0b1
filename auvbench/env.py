"""The Gymnasium environment of auvbench: :class:`AUVEnv`."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from auvbench.accel import accelerate
from auvbench.array_info import array_info, check_info_format
from auvbench.dynamics import VehicleModel, get_model
from auvbench.env_limits import check_env_kwargs
from auvbench.fast_step import KernelWorld, LayoutStep, fused_step, layout_step, load_state, start_episode
from auvbench.observations import EventTriggeredObservation, blind_out, make_observation
from auvbench.reward import TERM_NAMES, RewardConfig, reward_terms, total_reward
from auvbench.scenarios import (
    TRAIN_SEEDS,
    Current,
    Perturbations,
    RudderFailure,
    Scenario,
    ScenarioSpec,
    checked_layout_seed,
    get,
)
from auvbench.world import World


class AUVEnv(gym.Env):
    """
    ## Description
    An autonomous underwater vehicle (the REMUS 100, horizontal plane) cruising at 1.5 m/s from (0, 0) must
    reach a target circle while avoiding obstacles it only sees within its sensor range. This is the
    event-triggered reinforcement-learning task of Liu, Ma & Juan (Electronics 2024, 13(11), 2030) with the
    interpretations of auvbench's SPEC.md. The agent steers the rudder; the propeller keeps its shaft speed.

    ## Action Space
    `Box(-1, 1, (1,), float32)`: the rudder command as a fraction of `delta_max` (20 deg by default). Positive
    turns to starboard (heading increases). Finite values outside [-1, 1] are clipped; NaN or inf raise ValueError.

    ## Observation Space
    `Box(-1, 1, (4 + 2k,), float32)` for the default `observation="et"` (paper Eq. 4-9, `k = obstacle_slots`):

    | index | observation | unit before normalisation | normalised by |
    |-------|-------------|---------------------------|---------------|
    | 0 | heading psi (c) | rad | pi |
    | 1 | desired heading oh toward the target (Eq. 4) | rad | pi |
    | 2 | target x minus vehicle x | m | arena x extent |
    | 3 | target y minus vehicle y | m | arena y extent |
    | 4 + 2j | distance rho_o from the j-th nearest detected obstacle's surface (Eq. 6) | m | sensor range (Eq. 8) |
    | 5 + 2j | bearing alpha_o of that obstacle, 0 dead ahead (Eq. 7) | rad | pi (Eq. 9) |

    An undetected slot reads (1, 1). `observation="oracle"` sees every obstacle (distances normalised by the
    arena diagonal); `observation="sonar"` reads `sonar_rays` range-finder beams instead of the slots.

    ## Rewards
    Eq. 10-16 (SPEC §3): `r_t = -k_t (rho_t / (sqrt(x_max^2 + y_max^2) - phi_t) + |psi - oh| / pi)`;
    `r_o = -k_o ((1 - rho_bar_o) + (1 - |alpha_bar_o|))` for the nearest detected obstacle, with
    `k_o = k_o1 + E_r k_o2` (E_r = 1 inside the unsafe circle); events: -5 on entering an unsafe zone, -20 on a
    collision or on leaving the arena (-100 on the barrier scenarios, v1 and later), +15 on reaching the target.
    Not in the paper: `progress = k_p (rho_t before - rho_t after)`, k_p = 1 on the v3 random scenarios, else 0.
    Each term is in `info["reward_terms"]`. `reward="plain"` sets `k_o2 = 0`.

    ## Starting State
    The scenario's start (by default (0, 0), heading 0; random in the v1 random scenarios, with a random target),
    surge at cruise speed, sway, yaw rate and rudder zero. Random scenarios draw their layout from the reset seed
    (training seeds 0-9,999 when no seed is given; 10,000-10,999 are the held-out test layouts).

    ## Episode End
    Terminated on reaching the target (`info["is_success"]`), on a collision (centre distance within the
    obstacle's collision circle) or on leaving the arena. Truncated by the registration's `max_episode_steps`
    (300 steps of 0.5 s; 400 in the v1 and v2 random scenarios, 500 in v3).

    ## Arguments
    ```python
    import gymnasium as gym, auvbench
    env = gym.make("auvbench/SingleObstacle-v0", render_mode="rgb_array", dynamics="remus100",
                   observation="et", obstacle_slots=1, reward="et", reward_coefficients=None,
                   sensor_range=None, current=None, sensor_noise=None, action_delay=None, rudder_failure=None,
                   info_format="python")
    ```
    * `scenario`: a registered scenario name (or a :class:`~auvbench.scenarios.Scenario`).
    * `dynamics`: vehicle model, `"remus100"` (3-DOF, default) or `"nomoto"` (first-order yaw).
    * `observation`: `"et"`, `"blind"` (et with every obstacle field zeroed: the control for learned agents),
      `"oracle"` or `"sonar"`; `obstacle_slots`: obstacle slots of et/blind/oracle (default: the scenario's, 1 on
      the paper's and v0, 4 on v1, 10 on v2 and v3); `sonar_rays`: beams of sonar (default 16). Each is refused
      with an observation it does not apply to.
    * `reward`: `"et"` or `"plain"`; `reward_coefficients`: a dict of :class:`~auvbench.reward.RewardConfig` fields.
    * `sensor_range` (m beyond the obstacle surface), `current` (`(speed m/s, direction rad)`),
      `sensor_noise` (`(range std m, bearing std rad)`), `action_delay` (steps), `rudder_failure`
      (dict of :class:`~auvbench.scenarios.RudderFailure` fields): override the scenario's values.
    * `info_format`: `"python"` (default: plain Python values, the reward terms nested in `reward_terms`) or
      `"arrays"` (flat keys, fixed-shape numpy arrays padded to the scenario's largest layout, every key in every
      info: for vector envs that stack infos, e.g. TorchRL's `GymEnv(id, num_envs=n)`; :mod:`auvbench.array_info`).
      It shapes the info only.
    * Upper bounds (:mod:`auvbench.env_limits`): `obstacle_slots` <= 16, `sonar_rays` <= 360, `action_delay` <= 20
      steps, `sensor_range` <= 100 m, current speed <= 3 m/s, sensor noise std <= 5 m and <= pi/4 rad.

    ## Version History
    * v0: initial release (auvbench 0.1.0).
    * v1 (the random scenarios only, auvbench 0.2.0): random start, heading and target, three walls with one gap
      each across a channel, so that a route that never reads an obstacle fails (`auvbench.scenarios.VERSION_HISTORY`).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 2}

    def __init__(
        self,
        scenario: str | Scenario = "SingleObstacle",
        *,
        render_mode: str | None = None,
        dynamics: str = "remus100",
        observation: str = "et",
        obstacle_slots: int | None = None,
        sonar_rays: int | None = None,
        reward: str = "et",
        reward_coefficients: dict[str, Any] | None = None,
        sensor_range: float | None = None,
        current: tuple[float, float] | None = None,
        sensor_noise: tuple[float, float] | None = None,
        action_delay: int | None = None,
        rudder_failure: dict[str, Any] | None = None,
        info_format: str = "python",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        check_env_kwargs(
            obstacle_slots=obstacle_slots, sonar_rays=sonar_rays, sensor_range=sensor_range, current=current,
            sensor_noise=sensor_noise, action_delay=action_delay,
        )  # fmt: skip
        self.scenario = scenario if isinstance(scenario, Scenario) else get(scenario)
        self.info_format = check_info_format(info_format)
        self._array_info = info_format == "arrays"
        self.render_mode = render_mode
        self.model: VehicleModel = accelerate(get_model(dynamics))
        self._delta_max = self.model.delta_max
        if reward_coefficients is not None and not isinstance(reward_coefficients, Mapping):
            raise ValueError(f"reward_coefficients must be a dict of RewardConfig fields, got {reward_coefficients!r}")
        self.reward_config = RewardConfig.from_any(
            {**dict(self.scenario.reward_defaults), **(reward_coefficients or {}), "mode": reward}
        )
        self._overrides = _layout_overrides(sensor_range, current, sensor_noise, action_delay, rudder_failure)
        self.layout = self.layout_for_seed(0)
        max_obstacles = self.max_obstacles = (
            self.scenario.random.n_obstacles[1] if self.scenario.random is not None else len(self.layout.obstacles)
        )
        self.observation_type = make_observation(
            observation,
            obstacle_slots=obstacle_slots,
            max_obstacles=max_obstacles,
            sonar_rays=sonar_rays,
            default_slots=self.scenario.observation_slots,
        )
        self.observation_space = self.observation_type.space()
        self._blind = getattr(self.observation_type, "blind", False)
        self.action_space = gym.spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)
        self._fast = self._fast_constants()
        self.world = (World if self._fast is None else KernelWorld)(self.layout, self.model)
        self._load_world_into_step()
        self.layout_seed = 0
        self.trail: list[tuple[float, float]] = []
        self._renderer: Any = None

    def layout_for_seed(self, layout_seed: int) -> ScenarioSpec:
        """The layout an episode with ``layout_seed`` runs in, with this env's keyword overrides applied."""
        layout = self.scenario.layout(layout_seed)
        if not self._overrides:
            return layout
        perturbations = dataclasses.replace(layout.perturbations, **self._overrides.get("perturbations", {}))
        extra = {k: v for k, v in self._overrides.items() if k != "perturbations"}
        return dataclasses.replace(layout, perturbations=perturbations, **extra)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode. Random scenarios take their layout from ``options["layout_seed"]``, else from
        ``seed``, else from a training seed drawn with the env's generator."""
        super().reset(seed=seed)
        if self.scenario.randomised:
            if options and "layout_seed" in options:
                layout_seed = checked_layout_seed(options["layout_seed"], 'options["layout_seed"]')
            elif seed is not None:
                layout_seed = checked_layout_seed(seed, "seed")
            else:
                layout_seed = int(self.np_random.integers(TRAIN_SEEDS.start, TRAIN_SEEDS.stop))
            self.layout = self.layout_for_seed(layout_seed)
            self.layout_seed = layout_seed  # once its layout is drawn: a refused seed does not relabel the episode
        fused = self._fast is not None
        # A new layout, or a reward_config replaced since the step arrays were written, rewrites them.
        stale = self.layout is not self.world.layout or (fused and self._fast.reward is not self.reward_config)
        # The fused step detects the reset's events with its kernel, with the first observation; the last episode's
        # world takes its events from the arrays before they serve this one.
        if fused:
            self.world.settle()
        self.world = (KernelWorld if fused else World)(self.layout, self.model, detect_events=not fused)
        if fused:
            if stale:
                self._fast = self._fast_constants()
            observation = start_episode(self._fast, self.world, self.np_random)
            if self._blind:
                blind_out(observation)
        self.trail = [(self.world.vehicle.x, self.world.vehicle.y)]
        info = self._info(dict.fromkeys(TERM_NAMES, 0.0))  # the keys of every step's terms, none earned yet
        if self.render_mode == "human":
            self.render()
        if not fused:
            observation = self.observation_type.observe(self.world, self.np_random)
        if self._array_info:
            info = array_info(info, self.world, self.max_obstacles)
        return observation, info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        command = rudder_fraction(action) * self._delta_max
        if self._fast is not None:
            fast = self._fast
            obs, reward, terminated, info = fused_step(self.world, command, fast, self.layout_seed, self.np_random)
            if self._blind:
                blind_out(obs)
        else:
            obs, reward, terminated, info = self._reference_step(command)
        world = self.world
        self.trail.append(info["position"])
        if self._array_info:
            info = array_info(info, world, self.max_obstacles)
        elif terminated or world.steps >= self.layout.max_episode_steps:
            info["min_distance"] = np.array(world.min_distances, dtype=np.float64)
            info["min_clearance"] = np.array(world.min_clearances, dtype=np.float64)
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, info

    def _reference_step(self, command_rad: float) -> tuple[np.ndarray, float, bool, dict[str, Any]]:
        """The step from the world, reward, observation and info modules; :mod:`auvbench.fast_step` fuses it."""
        self.world.step(command_rad)
        events = self.world.events
        terms = reward_terms(self.reward_config, self.world)
        terminated = events.collision or events.success or events.out_of_bounds
        info = self._info(terms)
        obs = self.observation_type.observe(self.world, self.np_random)
        return obs, total_reward(terms), terminated, info

    def __getstate__(self) -> dict[str, Any]:
        """Pickling (``copy.deepcopy``, cloudpickle): everything but the step's arrays and compiled entry point,
        which are rebuilt from the world, the state they mirror, when unpickled."""
        state = self.__dict__.copy()
        state["_fast"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._fast = self._fast_constants()
        self._load_world_into_step()

    def _load_world_into_step(self) -> None:
        """The world's state, at any point of an episode, into the fused step's arrays (a new or unpickled env)."""
        if self._fast is not None:
            load_state(self._fast, self.world)

    def _fast_constants(self) -> LayoutStep | None:
        """The fused step's constants for the current layout, or None where the reference step runs."""
        if not isinstance(self.observation_type, EventTriggeredObservation):
            return None
        return layout_step(
            self.layout, self.model, self.reward_config, self.observation_type.slots, self.max_obstacles,
            getattr(self, "_fast", None),
        )  # fmt: skip

    def _info(self, terms: dict[str, float]) -> dict[str, Any]:
        return step_info(self.world, terms, self.layout_seed)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human' to make().")
            return None
        if self._renderer is None:
            from auvbench.render import TopDownRenderer

            self._renderer = TopDownRenderer(self.render_mode)
        return self._renderer.render(self.layout, self.world, self.trail)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def step_info(world: World, terms: dict[str, float], layout_seed: int) -> dict[str, Any]:
    """The info of every step (SPEC §4, docs/architecture.md) for the world's state; the multi-agent view uses it
    for each of its AUVs. Plain Python values (tuples, lists, floats, bools): the batched env's info holds arrays."""
    vehicle, events = world.vehicle, world.events
    layout = world.layout
    sensor_range = layout.sensor_range
    return {
        "position": (vehicle.x, vehicle.y),
        "heading": vehicle.psi,
        "speed": math.hypot(vehicle.u, vehicle.v),
        "rudder": vehicle.delta,
        "obstacle_positions": list(world.obstacle_positions),
        "obstacle_distances": list(events.distances),
        "detected": [d <= o.radius + sensor_range for d, o in zip(events.distances, layout.obstacles)],
        "in_unsafe_zone": list(events.unsafe),
        "is_success": events.success and not events.collision,
        "collision": events.collision,
        "out_of_bounds": events.out_of_bounds,
        "unsafe": any(events.unsafe),
        "reward_terms": terms,
        "layout_seed": layout_seed,
    }


def rudder_fraction(action: Any) -> float:
    """The action as a float in [-1, 1]; NaN or inf raise ValueError naming the action."""
    if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind == "f":
        value = float(action[0])  # the common case, without the conversions below (same float)
        if not math.isfinite(value):
            raise ValueError(f"action (rudder command) must be finite, got {action!r}")
        return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value
    values = np.asarray(action, dtype=np.float64).reshape(-1)
    if values.shape != (1,):
        raise ValueError(f"action must hold exactly one rudder command, got shape {np.shape(action)}: {action!r}")
    value = float(values[0])
    if not math.isfinite(value):
        raise ValueError(f"action (rudder command) must be finite, got {action!r}")
    return -1.0 if value < -1.0 else 1.0 if value > 1.0 else value


def _layout_overrides(
    sensor_range: float | None,
    current: tuple[float, float] | None,
    sensor_noise: tuple[float, float] | None,
    action_delay: int | None,
    rudder_failure: dict[str, Any] | None,
) -> dict[str, Any]:
    """The env kwargs that replace scenario values, validated by constructing their dataclasses."""
    overrides: dict[str, Any] = {}
    perturbations: dict[str, Any] = {}
    if sensor_range is not None:
        overrides["sensor_range"] = sensor_range
    if current is not None:
        speed, direction = _pair("current", current)
        perturbations["current"] = Current(speed=speed, direction=direction)
    if sensor_noise is not None:
        perturbations["range_noise_std"], perturbations["bearing_noise_std"] = _pair("sensor_noise", sensor_noise)
    if action_delay is not None:
        perturbations["action_delay"] = action_delay
    if rudder_failure is not None:
        if not isinstance(rudder_failure, (RudderFailure, Mapping)):
            raise ValueError(
                f"rudder_failure must be a dict of step, kind and factor (or a RudderFailure), got {rudder_failure!r}"
            )
        perturbations["rudder_failure"] = (
            rudder_failure if isinstance(rudder_failure, RudderFailure) else RudderFailure(**rudder_failure)
        )
    if perturbations:
        Perturbations(**perturbations)
        overrides["perturbations"] = perturbations
    return overrides


def _pair(name: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}")
    return float(value[0]), float(value[1])
