"""The canonical evaluation protocol of each scenario version (SPEC §5, §9): one definition, used by the
evaluator's defaults and by the leaderboard's ``validate``.

A protocol is the reset seeds of the evaluation episodes (one episode per seed, the same for every agent)
and deterministic actions. It is derived from the scenario, not listed per scenario, so a scenario
registered later gets one without an edit here:

- a fixed layout (``SingleObstacle-v0``, ...): one episode, on the first held-out test seed (the layout is
  fixed; the seed only drives sensor noise, which is zero on the paper scenarios);
- a random layout at version 0 (``RandomStatic-v0``, ...): the first 100 held-out test seeds, 10000-10099;
- a random layout at version 1 or later: all 1,000 held-out test seeds, 10000-10999 (the batched
  evaluator scores them in a fraction of a second per agent).

Anything else (``--seeds``, ``--episodes``, stochastic actions) is "not a leaderboard protocol": the
evaluator still runs it for local use and says so in its result.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from auvbench.scenarios.random_layouts import TEST_SEEDS
from auvbench.scenarios.registry import Scenario, get

NOT_CANONICAL = "not a leaderboard protocol"
"""``evaluation.protocol`` of a result whose seeds or actions are not the canonical protocol's."""
V0_RANDOM_EPISODES = 100
"""Test seeds of a random scenario's version 0 (what its committed entries were scored on)."""
_VERSIONED = re.compile(r"^(?:auvbench/)?(?P<name>[A-Za-z0-9_]+)(?:-v(?P<version>[0-9]+))?$")


@dataclass(frozen=True)
class EvaluationProtocol:
    """The canonical evaluation of one scenario version.

    Attributes:
        name: a short label, e.g. ``"test-seeds-10000-10099"``, written to the result's ``evaluation.protocol``.
        seeds: the reset seed of each episode, in order (every agent plays each once).
        deterministic: actions are the policy's deterministic ones (always true on the leaderboard).
    """

    name: str
    seeds: tuple[int, ...]
    deterministic: bool = True

    @property
    def episodes_per_agent(self) -> int:
        return len(self.seeds)

    def describe(self) -> str:
        """For error messages: ``seeds 10000-10099, 100 episodes per agent, deterministic actions``."""
        first, last = self.seeds[0], self.seeds[-1]
        span = f"seed {first}" if first == last else f"seeds {first}-{last}"
        count = self.episodes_per_agent
        return f"{span}, {count} episode{'s' if count > 1 else ''} per agent, deterministic actions"


def canonical_protocol(randomised: bool, version: int) -> EvaluationProtocol:
    """The protocol of a scenario with random (or fixed) layouts at ``version`` (module docstring)."""
    if not randomised:
        count = 1
    elif version == 0:
        count = V0_RANDOM_EPISODES
    else:
        count = len(TEST_SEEDS)
    seeds = tuple(TEST_SEEDS[:count])
    name = f"test-seed-{seeds[0]}" if count == 1 else f"test-seeds-{seeds[0]}-{seeds[-1]}"
    return EvaluationProtocol(name, seeds)


def protocol_for(scenario: Scenario | str) -> EvaluationProtocol:
    """The canonical protocol of a registered scenario, or of a name such as ``"auvbench/RandomStatic-v1"``.

    A name without a version means the registered one; a versioned name may name an older version
    (whose retired entries keep their protocol). KeyError if the scenario is not registered.
    """
    if isinstance(scenario, Scenario):
        return canonical_protocol(scenario.randomised, scenario.version)
    match = _VERSIONED.match(scenario)
    if match is None:
        raise KeyError(f"not a scenario name: {scenario!r}")
    registered = get(match["name"])
    version = registered.version if match["version"] is None else int(match["version"])
    return canonical_protocol(registered.randomised, version)


def protocol_label(scenario: Scenario, seeds: list[int] | tuple[int, ...], deterministic: bool) -> str:
    """What the result's ``evaluation.protocol`` says: the canonical protocol's name, or :data:`NOT_CANONICAL`."""
    protocol = protocol_for(scenario)
    canonical = tuple(seeds) == protocol.seeds and deterministic == protocol.deterministic
    return protocol.name if canonical else NOT_CANONICAL
