"""The scenario registry: every registered scenario by name, with its version (SPEC §5).

A registered scenario's behaviour never changes silently: a change bumps its version and is recorded
in :data:`VERSION_HISTORY`.
"""

from __future__ import annotations

from dataclasses import dataclass

from auvbench.scenarios.paper import DYNAMIC_OBSTACLE, MULTI_OBSTACLE, SINGLE_OBSTACLE
from auvbench.scenarios.random_layouts import RandomLayoutConfig, generate
from auvbench.scenarios.spec import ScenarioSpec

NAMESPACE = "auvbench"


@dataclass(frozen=True)
class Scenario:
    """A registered scenario: one fixed layout, or a distribution of random layouts drawn by seed."""

    name: str
    version: int
    description: str
    fixed: ScenarioSpec | None = None
    random: RandomLayoutConfig | None = None

    def __post_init__(self) -> None:
        if (self.fixed is None) == (self.random is None):
            raise ValueError(f"scenario {self.name}: give exactly one of fixed or random")

    @property
    def versioned_name(self) -> str:
        return f"{self.name}-v{self.version}"

    @property
    def gym_id(self) -> str:
        return f"{NAMESPACE}/{self.versioned_name}"

    @property
    def randomised(self) -> bool:
        return self.random is not None

    @property
    def max_episode_steps(self) -> int:
        return self.layout(0).max_episode_steps

    def layout(self, seed: int) -> ScenarioSpec:
        """The layout of an episode; fixed scenarios ignore the seed."""
        if self.fixed is not None:
            return self.fixed
        assert self.random is not None
        return generate(self.random, self.name, seed)


_STATIC = RandomLayoutConfig()
_DYNAMIC = RandomLayoutConfig(moving_probability=0.5)
_HARD = {
    "current_speed": (0.1, 0.3),
    "range_noise_std": 0.5,
    "bearing_noise_std": 0.05,
    "action_delay": 1,
    "rudder_failure_steps": (40, 160),
    "rudder_failure_factor": 0.6,
}

_SCENARIOS = (
    Scenario("SingleObstacle", 0, "Paper Table 1: one static obstacle at (45, 0).", fixed=SINGLE_OBSTACLE),
    Scenario(
        "MultiObstacle", 0, "Paper Table 2: three static obstacles across the straight line.", fixed=MULTI_OBSTACLE
    ),
    Scenario("DynamicObstacle", 0, "Paper Table 3: one static and two moving obstacles.", fixed=DYNAMIC_OBSTACLE),
    Scenario("RandomStatic", 0, "1-6 static obstacles of radius 1-3 m, sensor range 25 m.", random=_STATIC),
    Scenario(
        "RandomDynamic", 0, "1-6 obstacles, about half moving at up to 0.8 m/s, sensor range 25 m.", random=_DYNAMIC
    ),
    Scenario(
        "RandomStaticHard",
        0,
        "RandomStatic with current 0.1-0.3 m/s, sensor noise, a one-step action "
        "delay and a rudder weakened to 60% from a random step.",
        random=RandomLayoutConfig(**_HARD),
    ),
    Scenario(
        "RandomDynamicHard",
        0,
        "RandomDynamic with the perturbations of RandomStaticHard.",
        random=RandomLayoutConfig(moving_probability=0.5, **_HARD),
    ),
)

_BY_NAME = {s.name: s for s in _SCENARIOS}

VERSION_HISTORY: dict[str, list[str]] = {
    s.versioned_name: ["v0: initial release (auvbench 0.1.0)."] for s in _SCENARIOS
}
"""Per versioned name, what each version changed."""

PAPER_SCENARIOS = ("SingleObstacle-v0", "MultiObstacle-v0", "DynamicObstacle-v0")
RANDOM_SCENARIOS = ("RandomStatic-v0", "RandomDynamic-v0")


def names() -> list[str]:
    """Versioned names of every registered scenario, e.g. ``"SingleObstacle-v0"``."""
    return [s.versioned_name for s in _SCENARIOS]


def get(name: str) -> Scenario:
    """Look a scenario up by ``"SingleObstacle"``, ``"SingleObstacle-v0"`` or ``"auvbench/SingleObstacle-v0"``."""
    if not isinstance(name, str):
        raise TypeError(f"scenario name must be a string, got {type(name).__name__}")
    bare = name.removeprefix(f"{NAMESPACE}/")
    base, _, version = bare.partition("-v")
    scenario = _BY_NAME.get(base)
    if scenario is None or (version and version != str(scenario.version)):
        raise KeyError(f"unknown scenario {name!r}; registered: {names()}")
    return scenario
