"""The three scenarios of the paper's Section 4 with SPEC §5's exact numbers.

Common to all: start (0, 0) heading 0, target (95, 0) with radius 1 m, obstacles of radius 1.5 m
(collision 2 m, unsafe 4 m, detection 6 m from the centre), arena x in [-10, 110], y in [-40, 40],
at most 300 steps of 0.5 s.
"""

from __future__ import annotations

from auvbench.scenarios.spec import Motion, Obstacle, ScenarioSpec

PAPER_OBSTACLE_RADIUS = 1.5  # m

SINGLE_OBSTACLE = ScenarioSpec(
    name="SingleObstacle",
    obstacles=(Obstacle(position=(45.0, 0.0), radius=PAPER_OBSTACLE_RADIUS),),
)
"""Paper Section 4.1, Table 1: one static obstacle at (45, 0) on the straight line to the target."""

MULTI_OBSTACLE = ScenarioSpec(
    name="MultiObstacle",
    obstacles=(
        Obstacle(position=(25.0, 1.5), radius=PAPER_OBSTACLE_RADIUS),
        Obstacle(position=(50.0, -1.5), radius=PAPER_OBSTACLE_RADIUS),
        Obstacle(position=(72.0, 1.5), radius=PAPER_OBSTACLE_RADIUS),
    ),
)
"""Paper Section 4.2, Table 2. The paper gives no coordinates; SPEC §5's layout blocks the straight line and
leaves a corridor the vehicle's turning radius can follow."""

DYNAMIC_OBSTACLE = ScenarioSpec(
    name="DynamicObstacle",
    obstacles=(
        Obstacle(
            position=(25.0, 12.5),
            radius=PAPER_OBSTACLE_RADIUS,
            motion=Motion(end_a=(25.0, 15.0), end_b=(25.0, -15.0), speed=0.75, toward="b"),
        ),
        Obstacle(position=(50.0, -1.5), radius=PAPER_OBSTACLE_RADIUS),
        Obstacle(
            position=(86.0, -24.0),
            radius=PAPER_OBSTACLE_RADIUS,
            motion=Motion(end_a=(86.0, -24.0), end_b=(58.0, 24.0), speed=0.6, toward="b"),
        ),
    ),
)
"""Paper Section 4.3, Table 3: obstacle 2 static; obstacles 1 and 3 move back and forth at 0.75 and 0.6 m/s,
phased so that the straight-line cruise-speed transit collides with both."""
