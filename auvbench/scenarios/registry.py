"""The scenario registry: every registered scenario by name, with its version (SPEC §5).

A registered scenario's behaviour never changes silently: a change bumps its version and is recorded
in :data:`VERSION_HISTORY`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from auvbench.scenarios import barrier_layouts, random_layouts
from auvbench.scenarios.barrier_layouts import BarrierLayoutConfig
from auvbench.scenarios.paper import DYNAMIC_OBSTACLE, MULTI_OBSTACLE, SINGLE_OBSTACLE
from auvbench.scenarios.random_layouts import RandomLayoutConfig
from auvbench.scenarios.spec import ScenarioSpec

NAMESPACE = "auvbench"


@dataclass(frozen=True)
class Scenario:
    """A registered scenario: one fixed layout, or a distribution of random layouts drawn by seed."""

    name: str
    version: int
    description: str
    fixed: ScenarioSpec | None = None
    random: RandomLayoutConfig | BarrierLayoutConfig | None = None
    observation_slots: int = 1  # the et observation's default obstacle_slots (the paper's is 1)
    track: str = "paper"  # leaderboard track: "main", "paper" (reproduction); frozen: "v2-random", "v1-random", ...
    reward_defaults: tuple[tuple[str, float], ...] = ()  # RewardConfig fields this scenario sets by default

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
        """The time limit (steps); a barrier family states it, so registering draws no layout."""
        if isinstance(self.random, BarrierLayoutConfig):
            return self.random.max_episode_steps
        return self.layout(0).max_episode_steps

    def layout(self, seed: int) -> ScenarioSpec:
        """The layout of an episode; fixed scenarios ignore the seed."""
        if self.fixed is not None:
            return self.fixed
        if isinstance(self.random, BarrierLayoutConfig):  # the registered scenarios' layouts are checked by the tests
            return barrier_layouts.generate(self.random, self.name, seed, check=id(self) not in _TESTED_SCENARIOS)
        assert self.random is not None
        return random_layouts.generate(self.random, self.name, seed)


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

_BARRIER_STATIC = BarrierLayoutConfig()
# A weakened rudder (a 28 m turning radius) and the current's drift need room: gaps stay 8 m farther from the edges.
# The mover is slower and not timed to meet the vehicle (with an on-time mover the privileged controller fell to 82%).
_BARRIER_HARD = {**_HARD, "gap_centre": (-16.0, 16.0), "gap_shift": 20.0, "mover_speed": (0.2, 0.4), "mover_miss": 20.0}
_BARRIER_DYNAMIC = BarrierLayoutConfig(n_movers=1)
_V1_SLOTS = 4  # a wall's gap shows as the space between the nearest detected obstacles
# A v1 route takes about 270 steps, over which Eq. 11's per-step target term sums to about -60: with the paper's
# -20, crashing at the first wall (about -40) paid as well as reaching the target (about -45), and the pilot's
# agents learned to crash. -100 makes ending early the worse choice (reward_coefficients overrides it).
_V1_REWARD = (("collision_penalty", -100.0), ("out_of_bounds_penalty", -100.0))

_SCENARIOS = (
    Scenario("SingleObstacle", 0, "Paper Table 1: one static obstacle at (45, 0).", fixed=SINGLE_OBSTACLE),
    Scenario(
        "MultiObstacle", 0, "Paper Table 2: three static obstacles across the straight line.", fixed=MULTI_OBSTACLE
    ),
    Scenario("DynamicObstacle", 0, "Paper Table 3: one static and two moving obstacles.", fixed=DYNAMIC_OBSTACLE),
    Scenario(
        "RandomStatic",
        0,
        "1-6 static obstacles of radius 1-3 m, sensor range 25 m.",
        random=_STATIC,
        track="v0-random",
    ),
    Scenario(
        "RandomDynamic",
        0,
        "1-6 obstacles, about half moving at up to 0.8 m/s, sensor range 25 m.",
        random=_DYNAMIC,
        track="v0-random",
    ),
    Scenario(
        "RandomStaticHard",
        0,
        "RandomStatic with current 0.1-0.3 m/s, sensor noise, a one-step action "
        "delay and a rudder weakened to 60% from a random step.",
        random=RandomLayoutConfig(**_HARD),
        track="v0-random",
    ),
    Scenario(
        "RandomDynamicHard",
        0,
        "RandomDynamic with the perturbations of RandomStaticHard.",
        random=RandomLayoutConfig(moving_probability=0.5, **_HARD),
        track="v0-random",
    ),
    Scenario(
        "RandomStatic",
        1,
        "Random start, heading and target; three walls across a 64 m channel, one gap each at a random place.",
        random=_BARRIER_STATIC,
        observation_slots=_V1_SLOTS,
        track="v1-random",
        reward_defaults=_V1_REWARD,
    ),
    Scenario(
        "RandomDynamic",
        1,
        "RandomStatic-v1 with an obstacle patrolling across the channel between the first two walls at "
        "0.3-0.5 m/s, timed to cross the gap-to-gap line when the vehicle gets there.",
        random=_BARRIER_DYNAMIC,
        observation_slots=_V1_SLOTS,
        track="v1-random",
        reward_defaults=_V1_REWARD,
    ),
    Scenario(
        "RandomStaticHard",
        1,
        "RandomStatic-v1 with the perturbations of RandomStaticHard-v0, its gaps kept 8 m farther from the edges.",
        random=BarrierLayoutConfig(**_BARRIER_HARD),
        observation_slots=_V1_SLOTS,
        track="v1-random",
        reward_defaults=_V1_REWARD,
    ),
    Scenario(
        "RandomDynamicHard",
        1,
        "RandomDynamic-v1 with the perturbations of RandomStaticHard-v0, its gaps kept 8 m farther from the edges "
        "and a slower mover (0.2-0.4 m/s) not timed to meet the vehicle.",
        random=BarrierLayoutConfig(n_movers=1, **_BARRIER_HARD),
        observation_slots=_V1_SLOTS,
        track="v1-random",
        reward_defaults=_V1_REWARD,
    ),
)

# v2 of the main track: the same walls, seen farther and by more slots, and a target that takes a turn, not aim.
# The learnability pilot of v1 (leaderboard/reference/pilot/) found a sighted ET-SAC-ERE no better than its blind
# twin: from 20 m before a wall, the gap's two flanking obstacles were both among the 4 nearest detected ones within
# 25 m on only 60%, 43% and 41% of the three walls (test seeds 10000-10199, vehicle at the previous gap's y), so a
# reactive policy could not see where to turn; with 40 m and 10 slots they are on 100%, 96% and 100%
# (leaderboard/reference/pilot/gap_visibility.py). And 32 of the 42 pilot episodes that got past the last wall then
# missed the 1 m target circle, 18 of them by less than 3 m (target_misses.py there): homing precision with a 17 m
# turning radius, not avoidance. The layouts (walls, gaps, plugs, movers) are v1's, seed for seed.
_V2_LAYOUT = {"sensor_range": 40.0, "target_radius": 3.0}
_V2_SLOTS = 10


def _v2(v1: Scenario) -> Scenario:
    assert isinstance(v1.random, BarrierLayoutConfig)
    return replace(
        v1,
        version=2,
        description=v1.description.replace("-v1", "-v2"),
        random=replace(v1.random, **_V2_LAYOUT),
        observation_slots=_V2_SLOTS,
        track="v2-random",
    )


_SCENARIOS = _SCENARIOS + tuple(_v2(s) for s in _SCENARIOS if s.version == 1)

# v3 of the main track: v2's walls farther apart and the progress term in the reward (why: _V3_WHY below and
# docs/scenarios.md, "Why v3"). Every other quantity is drawn from the same uniforms, seed for seed.
_V3_LAYOUT = {
    "arena": (-10.0, 250.0, -32.0, 32.0),
    "first_barrier_x": (55.0, 60.0),
    "barrier_spacing": (60.0, 66.0),
    "target_x": (222.0, 232.0),
    "max_episode_steps": 500,
}
_V3_REWARD = (*_V1_REWARD, ("k_p", 1.0))


def _v3(v2: Scenario) -> Scenario:
    assert isinstance(v2.random, BarrierLayoutConfig)
    return replace(
        v2,
        version=3,
        description=v2.description.replace("-v2", "-v3").replace("walls across", "walls 60-66 m apart across"),
        random=replace(v2.random, **_V3_LAYOUT),
        reward_defaults=_V3_REWARD,
        track="main",
    )


_SCENARIOS = _SCENARIOS + tuple(_v3(s) for s in _SCENARIOS if s.version == 2)

_BY_VERSIONED_NAME = {s.versioned_name: s for s in _SCENARIOS}
# The registered barrier scenarios, whose layouts the tests check on a sample of seeds
# (tests/test_barrier_layouts.py), by identity (hashing costs more than skipping the checks saves): their resets
# skip re-running the checks; any other Scenario, a user's own or a copy included, gets a checked spec.
_TESTED_SCENARIOS = frozenset(id(s) for s in _SCENARIOS if isinstance(s.random, BarrierLayoutConfig))
_LATEST = {s.name: s for s in sorted(_SCENARIOS, key=lambda s: s.version)}

_V1_WHY = (
    "v1: a new layout family (auvbench 0.2.0). In v0 the start, heading and target never move and the obstacles "
    "stay near the x axis, so a fixed detour that never reads an obstacle reached the target on 92-94% of the "
    "held-out layouts; v1 randomises start, heading and target and blocks the channel with walls whose gaps "
    "lie at random places, so the route has to be found by sensing. v0 stays registered and frozen."
)
_V2_WHY = (
    "v2 (auvbench 0.3.0): v1's layouts, seed for seed, with a sensor range of 40 m (was 25 m), 10 obstacle slots "
    "(was 4) and a 3 m target radius (was 1 m). v1's default observation could not show a wall's gap early enough "
    "to turn to it (from 20 m before a wall both obstacles flanking the gap were among the 4 nearest detected "
    "ones on only 41-60% of the walls), and 32 of the 42 pilot episodes that got past the last wall then missed the "
    "1 m target circle, a test of homing precision rather than avoidance. v1 stays registered and frozen."
)
_V3_WHY = (
    "v3 (auvbench 0.4.0): v2's walls 10-18 m farther apart (60-66 m, the first 55-60 m from the start, the target "
    "222-232 m along, 500 steps) and a progress term in the reward (k_p = 1 per metre of approach to the target). "
    "v2's learnability pilot reached 0.09-0.10 held-out success: a gap up to 24 m across from the last took an "
    "S-turn of about 32 m along at full rudder, all the room between two walls, and Eq. 11's cost per step made "
    "passing a wall and crashing at the next pay less than crashing at the first. v2 stays registered and frozen."
)
_WHY = {
    0: ["v0: initial release (auvbench 0.1.0)."],
    1: [_V1_WHY],
    2: [_V1_WHY, _V2_WHY],
    3: [_V1_WHY, _V2_WHY, _V3_WHY],
}
VERSION_HISTORY: dict[str, list[str]] = {s.versioned_name: _WHY[s.version] for s in _SCENARIOS}
"""Per versioned name, what each version changed."""

PAPER_SCENARIOS = ("SingleObstacle-v0", "MultiObstacle-v0", "DynamicObstacle-v0")
RANDOM_SCENARIOS = ("RandomStatic-v0", "RandomDynamic-v0")
MAIN_TRACK = ("RandomStatic-v3", "RandomDynamic-v3", "RandomStaticHard-v3", "RandomDynamicHard-v3")
"""The leaderboard's main track: the newest random scenarios, which a blind route cannot solve."""
V2_RANDOM = ("RandomStatic-v2", "RandomDynamic-v2", "RandomStaticHard-v2", "RandomDynamicHard-v2")
"""The v2 random scenarios, frozen: too little room between walls, and a reward that paid for crashing early."""
V1_RANDOM = ("RandomStatic-v1", "RandomDynamic-v1", "RandomStaticHard-v1", "RandomDynamicHard-v1")
"""The v1 random scenarios, frozen: their default observation cannot show a wall's gap in time."""


def names() -> list[str]:
    """Versioned names of every registered scenario, e.g. ``"SingleObstacle-v0"``."""
    return [s.versioned_name for s in _SCENARIOS]


def get(name: str) -> Scenario:
    """Look a scenario up by ``"RandomStatic-v0"`` or ``"auvbench/RandomStatic-v0"``; a bare name such as
    ``"RandomStatic"`` gives its newest version, as ``gymnasium.make`` does."""
    if not isinstance(name, str):
        raise TypeError(f"scenario name must be a string, got {type(name).__name__}")
    bare = name.removeprefix(f"{NAMESPACE}/")
    base, _, version = bare.partition("-v")
    scenario = _BY_VERSIONED_NAME.get(bare) if version else _LATEST.get(base)
    if scenario is None:
        raise KeyError(f"unknown scenario {name!r}; registered: {names()}")
    return scenario
