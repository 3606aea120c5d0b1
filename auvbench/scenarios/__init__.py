"""Scenario specifications and the registry (SPEC §5)."""

from auvbench.scenarios.random_layouts import TEST_SEEDS, TRAIN_SEEDS, RandomLayoutConfig, checked_layout_seed
from auvbench.scenarios.registry import (
    PAPER_SCENARIOS,
    RANDOM_SCENARIOS,
    VERSION_HISTORY,
    Scenario,
    get,
    names,
)
from auvbench.scenarios.spec import (
    Arena,
    Current,
    Motion,
    Obstacle,
    Perturbations,
    RudderFailure,
    ScenarioSpec,
)

__all__ = [
    "PAPER_SCENARIOS",
    "RANDOM_SCENARIOS",
    "TEST_SEEDS",
    "TRAIN_SEEDS",
    "VERSION_HISTORY",
    "Arena",
    "Current",
    "Motion",
    "Obstacle",
    "Perturbations",
    "RandomLayoutConfig",
    "RudderFailure",
    "Scenario",
    "ScenarioSpec",
    "checked_layout_seed",
    "get",
    "names",
]
