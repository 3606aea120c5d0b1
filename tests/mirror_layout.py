"""A test layout whose straight route reaches the branches random layouts rarely do (used by the equivalence
tests of the fused single-env step and of the batched env)."""

from __future__ import annotations

from auvbench.scenarios import Arena, Obstacle, Scenario, ScenarioSpec


def mirror_scenario(max_episode_steps: int = 120) -> Scenario:
    """Two equal obstacles mirrored about the straight route: flown straight, they are exactly equally far (a tie
    the observation breaks by bearing), inside the unsafe margin but clear of a collision, and the target is hit."""
    spec = ScenarioSpec(
        name="Mirror",
        obstacles=(Obstacle((20.0, 4.0), 1.5), Obstacle((20.0, -4.0), 1.5), Obstacle((34.0, 12.0), 1.5)),
        start=(0.0, 0.0, 0.0),
        target=(40.0, 0.0),
        target_radius=1.0,
        arena=Arena(-10.0, 50.0, -15.0, 15.0),
        sensor_range=4.5,
        collision_margin=0.5,
        unsafe_margin=3.0,
        max_episode_steps=max_episode_steps,
    )
    return Scenario(name="Mirror", version=0, description="test layout", fixed=spec, observation_slots=2)
