"""``verify``: re-evaluate a submission's agents and Monitor logs and compare with its claims (SPEC §9).

The agents are loaded by the evaluator's safe loader (a zip's weights only, into an allow-listed policy, nothing
unpickled; an ONNX model checked against the operator allow-list and limits, then run by ONNX Runtime). Every
value of the result (scenario layout, evaluation settings, agents' algorithms and formats, the logs' convergence,
every per-agent and per-episode number, every metric) is compared with what the re-evaluation gives. Every
evaluation is deterministic (the canonical protocol, which ``validate`` enforces), so integers must be equal and
floats agree within :data:`EXACT`, 2e-6 (the evaluator rounds its JSON to 6 decimals; this absorbs a last-digit
flip of float rounding, nothing more), with one exception: values that follow the trajectory continuously
(distances, returns, path lengths, positions: :data:`TRAJECTORY_KEYS`) agree within :data:`TRAJECTORY`, 1e-3.
The same agent on another CPU acts differently in the last float32 bits (torch's kernels differ between CPU
families), which moves a trajectory by micrometres: entries evaluated on an Intel Xeon and re-evaluated on an AMD
EPYC differed by up to 1.5e-4 in a per-episode minimum distance and 3.2e-5 in a return, with every outcome, count
and success rate equal. Outcomes, counts and every rate the ranking reads stay within 2e-6.

Booleans, strings, nulls, field names and list lengths must match exactly. A submission is ``verified``
only when nothing differs; the file never says so itself. A verified entry shows and is ranked by the
re-evaluated numbers (:attr:`Verification.recomputed`), not the claimed ones, so the tolerance is no room to
move up the ranking.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auvbench.leaderboard.validate import ValidSubmission, resolve_inside

COMPARED_BLOCKS = ("metrics", "per_agent", "logs", "agents", "evaluation", "scenario")
"""Every block of the result except ``schema_version`` and ``auvbench`` (the code that re-evaluates);
metrics first, so the first differences named are the leaderboard's numbers."""
SHOWN_DIFFERENCES = 10
FILE_KEYS = frozenset({"path", "sha256"})

Evaluator = Callable[[Mapping[str, Any], Path], dict[str, Any]]


@dataclass(frozen=True)
class Tolerance:
    """Numbers agree when ``|claimed - recomputed| <= max(absolute, relative * |claimed|)``."""

    relative: float
    absolute: float

    def agree(self, claimed: float, recomputed: float) -> bool:
        return abs(claimed - recomputed) <= max(self.absolute, self.relative * abs(claimed))

    def describe(self) -> str:
        return f"relative {self.relative:g}, absolute {self.absolute:g}"


def tolerance_at(where: str, tolerance: Tolerance) -> Tolerance:
    """:data:`TRAJECTORY` for a value under one of :data:`TRAJECTORY_KEYS` in the JSON path ``where``
    (``per_agent[0].episodes[3].min_distance[1]``), else ``tolerance``."""
    keys = {part.split("[", 1)[0] for part in where.split(".")}
    return TRAJECTORY if keys & TRAJECTORY_KEYS else tolerance


EXACT = Tolerance(relative=0.0, absolute=2e-6)
"""Equal up to two units of the 6th decimal the evaluator's JSON keeps: every float but the trajectory values."""
TRAJECTORY = Tolerance(relative=0.0, absolute=1e-3)
"""Trajectory values (m, or reward units for returns) agree within 1 mm: float32 policy arithmetic differs between
CPU families (module docstring)."""
TRAJECTORY_KEYS = frozenset(
    {
        "min_distance", "min_clearance", "mean_min_distance", "mean_min_clearance", "path_length",
        "mean_path_length", "episode_return", "mean_return", "iqm_return", "reward_per_step",
        "mean_reward_per_step", "positions", "obstacle_distances",
    }
)  # fmt: skip
"""Result fields whose values follow the vehicle's path continuously; a float under one of them (at any depth)
is compared with :data:`TRAJECTORY`."""


@dataclass(frozen=True)
class Verification:
    """The outcome of :func:`verify_submission`: ``verified``, one line per differing value, and the
    re-evaluated result block (None where nothing was re-evaluated), whose numbers a verified entry shows and is
    ranked by: a claim nudged within the tolerance then gains nothing."""

    verified: bool
    differences: tuple[str, ...]
    tolerance: Tolerance
    recomputed: Mapping[str, Any] | None = None

    def summary(self) -> str:
        if self.verified:
            return (
                f"re-evaluated: every metric agrees (tolerance {self.tolerance.describe()}; trajectory values "
                f"{TRAJECTORY.describe()})"
            )
        shown = list(self.differences[:SHOWN_DIFFERENCES])
        if len(self.differences) > SHOWN_DIFFERENCES:
            shown.append(f"and {len(self.differences) - SHOWN_DIFFERENCES} more")
        return "not verified: " + "; ".join(shown)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def compare(
    claimed: Any,
    recomputed: Any,
    tolerance: Tolerance,
    where: str,
    skipped: frozenset[str] = FILE_KEYS,
    typed: bool = False,
) -> list[str]:
    """One line per value that differs between ``claimed`` and ``recomputed``, named by its JSON path.

    Keys in ``skipped`` are not compared; by default the file references (``path``/``sha256`` keys):
    re-evaluation reads the files from their place in the repository, which validation already matched against
    their sha256. ``typed``: an int on one side and a float on the other differ (a document built by this code,
    whose ranks and counts are ints: a rank of 1.000001 is no rank), else ints and floats compare as numbers.
    """
    if isinstance(claimed, Mapping) and isinstance(recomputed, Mapping):
        lines = []
        for key in sorted(set(claimed) | set(recomputed)):
            if key in skipped:
                continue
            if key not in recomputed:
                lines.append(f"{where}.{key}: claimed {claimed[key]!r}, the evaluator gives no such field")
            elif key not in claimed:
                lines.append(f"{where}.{key}: missing; re-evaluated {recomputed[key]!r}")
            else:
                lines += compare(claimed[key], recomputed[key], tolerance, f"{where}.{key}", skipped, typed)
        return lines
    if isinstance(claimed, list) and isinstance(recomputed, list):
        if len(claimed) != len(recomputed):
            return [f"{where}: claimed {len(claimed)} values, re-evaluated {len(recomputed)}"]
        lines = []
        for index, (a, b) in enumerate(zip(claimed, recomputed, strict=True)):
            lines += compare(a, b, tolerance, f"{where}[{index}]", skipped, typed)
        return lines
    if _is_number(claimed) and _is_number(recomputed):
        both_int = isinstance(claimed, int) and isinstance(recomputed, int)
        agree = claimed == recomputed if both_int else tolerance_at(where, tolerance).agree(claimed, recomputed)
        if agree and not (typed and isinstance(claimed, int) != isinstance(recomputed, int)):
            return []
    elif claimed == recomputed and type(claimed) is type(recomputed):
        return []
    return [f"{where}: claimed {claimed!r}, re-evaluated {recomputed!r}"]


def verify_submission(submission: ValidSubmission, root: Path, evaluator: Evaluator) -> Verification:
    """Re-run ``evaluator`` on a validated submission's result block and compare (module docstring).

    ``evaluator(result, root)`` re-evaluates the agents and logs that ``result`` names, with its
    scenario and evaluation settings, and returns a fresh result block.
    """
    claimed = submission.result
    tolerance = EXACT
    if submission.retired:
        reason = (
            f"scenario {submission.scenario_name} is now at version {submission.current_version}; "
            f"entries for version {claimed['scenario']['version']} are retired and not re-evaluated"
        )
        return Verification(False, (reason,), tolerance)
    try:
        recomputed = evaluator(claimed, Path(root))
    except Exception as error:  # untrusted agents can fail the evaluator in many ways: report, not crash
        # Files are named relative to the root: the leaderboard must not depend on where it is checked out.
        reason = " ".join(str(error).split()).replace(f"{Path(root).resolve()}/", "") or type(error).__name__
        return Verification(False, (f"re-evaluation failed: {reason}",), tolerance)
    differences = []
    for block in COMPARED_BLOCKS:
        differences += compare(claimed[block], recomputed.get(block), tolerance, block)
    return Verification(not differences, tuple(differences), tolerance, recomputed)


def reevaluate(result: Mapping[str, Any], root: Path) -> dict[str, Any]:
    """Re-run the evaluator exactly as ``python -m auvbench.evaluate`` would for the result's runs.

    The agents are read with the evaluator's safe loader only (never ``trust``): a zip's weights into an
    allow-listed policy, nothing unpickled; an ONNX model checked, then run by ONNX Runtime. The scenario, env
    kwargs and claimed ``algo`` come from the result, the seeds from the scenario's canonical protocol (which
    ``validate`` requires the claim to use), and actions are deterministic; the answer is rounded like the
    evaluator's JSON output. Results written before the evaluator labelled its protocol lack
    ``evaluation.protocol``; the label is then left out of the answer too (their seeds are compared all the
    same); likewise ``agents[].format`` for the zips of results written before it existed (an ONNX agent's
    result must carry it).
    """
    import gymnasium as gym

    from auvbench.evaluate import load_agent
    from auvbench.evaluate.agents import score_agents
    from auvbench.evaluate.result import AgentInfo, dumps_result
    from auvbench.scenarios import get
    from auvbench.scenarios.protocol import protocol_for

    root = Path(root)
    scenario = get(result["scenario"]["id"])
    protocol = protocol_for(scenario)
    evaluation = result["evaluation"]
    env_kwargs = dict(evaluation["env_kwargs"])
    env = gym.make(scenario.gym_id, **env_kwargs)
    observation_space, action_space = env.observation_space, env.action_space
    env.close()

    def loaded_agents() -> Iterator[tuple[Any, AgentInfo]]:  # each agent loaded when its turn comes
        for agent in result["agents"]:
            path = resolve_inside(root, agent["path"])
            loaded = load_agent(path, observation_space, action_space, algo=agent.get("algo"))
            yield loaded.policy, AgentInfo(agent["path"], loaded.sha256, loaded.algo, loaded.format)

    logs = [resolve_inside(root, log["path"]) for log in result["logs"]]
    scored = score_agents(
        loaded_agents(), scenario, seeds=list(protocol.seeds), env_kwargs=env_kwargs, log_paths=logs,
        deterministic=protocol.deterministic,
    )  # fmt: skip
    recomputed = json.loads(dumps_result(scored))
    if "protocol" not in evaluation:
        del recomputed["evaluation"]["protocol"]
    for claimed, agent in zip(result["agents"], recomputed["agents"]):
        if "format" not in claimed and agent["format"] == "sb3-zip":  # written before the field existed
            del agent["format"]
    return recomputed
