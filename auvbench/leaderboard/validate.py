"""``validate``: a submission is well formed, its files are the ones it names, its numbers agree (SPEC §9).

A submission is untrusted input. It is parsed with :mod:`json` only (no NaN or Infinity, no duplicate keys,
bounded size and nesting depth), checked with the JSON Schema of :mod:`auvbench.leaderboard.schema`, and
nothing in it is ever executed or unpickled. Every path it names must be relative to the repository root
and stay inside it.

Each problem is one line ``<json path>: <what is wrong, with the value>``; :class:`InvalidSubmissionError`
carries them all, so a contributor sees every problem in one run.
"""

from __future__ import annotations

import csv
import datetime
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from auvbench import scenarios
from auvbench.evaluate.agents import task_overrides
from auvbench.evaluate.loading import sha256_file
from auvbench.leaderboard.schema import load_schema, result_problems, schema_problems
from auvbench.scenarios.protocol import canonical_protocol

MAX_FILE_BYTES = 10_000_000
"""Largest file a submission may reference (agents, logs, figures; a result file has its own bound): the repository
stays small."""
MAX_JSON_BYTES = MAX_FILE_BYTES
"""Largest submission file, embedded result included (the same 10 MB as any referenced file)."""
MAX_RESULT_BYTES = 32_000_000
"""Largest ``result_file``: the evaluator writes about 1.3 MB per run of 1,000 held-out episodes (two-space indented
JSON, one record per episode), so a result of 20 runs (about 26 MB) fits; 10 MB would stop at 7 runs."""
MAX_JSON_DEPTH = 64
"""Deepest nesting of arrays and objects in a submission or result (the evaluator's result nests 6 deep)."""
SHAPE_ONLY_KWARGS = ("info_format",)
"""Env kwargs that shape the env's output and not the task: an entry with one would be ranked as a task of its own."""
GYM_ID = re.compile(r"^(?:auvbench/)?(?P<name>[A-Za-z0-9_]+)-v(?P<version>[0-9]+)$")
"""A versioned scenario id: ``auvbench/SingleObstacle-v0`` or ``SingleObstacle-v0``."""
# The ``training_audit`` of an entry: audited, not needed (fixed layout), or unaudited (check_training_logs).
AUDITED = "layout seeds recorded: no training episode used a held-out test seed"
NOT_APPLICABLE = "not needed: a fixed layout (the layout seed does not change the episode)"
UNAUDITED = "unaudited: the Monitor logs do not record layout_seed (accepted on version 0 only)"
LAYOUT_SEED_COLUMN = "layout_seed"
"""The Monitor column (``info_keywords``) holding each training episode's layout seed."""


class InvalidSubmissionError(ValueError):
    """A submission failed validation; ``problems`` holds one line per failure."""

    def __init__(self, source: str, problems: list[str]) -> None:
        super().__init__(f"{source}: " + f"\n{source}: ".join(problems))
        self.source = source
        self.problems = problems


@dataclass(frozen=True)
class ValidSubmission:
    """A submission that passed every check.

    ``rel_path`` is the submission file relative to the root (POSIX), ``data`` the parsed file,
    ``result`` the evaluator's result block (embedded or loaded from ``result_file``),
    ``scenario_name`` the registry name, ``current_version`` the version registered now and
    ``training_audit`` what the Monitor logs show about the training layouts (:func:`check_training_logs`).
    """

    rel_path: str
    sha256: str
    data: dict[str, Any]
    result: dict[str, Any]
    scenario_name: str
    current_version: int
    training_audit: str = NOT_APPLICABLE
    registered_versions: tuple[int, ...] = ()

    @property
    def retired(self) -> bool:
        """The version this entry was evaluated on is no longer registered (a registered older version, such as
        the frozen v0, v1 and v2 random scenarios beside v3, stays live: its entries are verified and ranked)."""
        return self.result["scenario"]["version"] not in (self.registered_versions or (self.current_version,))


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not valid JSON")


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    keys = [key for key, _ in pairs]
    duplicates = sorted({key for key in keys if keys.count(key) > 1})
    if duplicates:
        raise ValueError(f"duplicate key(s) {', '.join(map(repr, duplicates))}")
    return dict(pairs)


def load_json(path: Path, max_bytes: int = MAX_JSON_BYTES) -> Any:
    """Parse an untrusted JSON file strictly: at most ``max_bytes``, no NaN/Infinity, no duplicate keys.

    Raises ValueError with a one-line reason.
    """
    size = path.stat().st_size
    if size > max_bytes:
        raise ValueError(f"file is {size} bytes, more than the {max_bytes} allowed")
    try:
        document = json.loads(
            path.read_bytes().decode("utf-8"),
            parse_constant=_reject_constant,
            object_pairs_hook=_no_duplicate_keys,
        )
    except UnicodeDecodeError as error:
        raise ValueError(f"not UTF-8 text ({error.reason} at byte {error.start})") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"not valid JSON: {error.msg} at line {error.lineno} column {error.colno}") from None
    except RecursionError:
        raise ValueError(f"arrays and objects nested more than {MAX_JSON_DEPTH} deep") from None
    depth = json_depth(document)
    if depth > MAX_JSON_DEPTH:
        raise ValueError(f"arrays and objects nested {depth} deep, more than the {MAX_JSON_DEPTH} allowed")
    return document


def json_depth(document: Any) -> int:
    """How deeply arrays and objects nest in a parsed JSON document (iteratively: no recursion limit)."""
    deepest, stack = 0, [(document, 1)]
    while stack:
        value, depth = stack.pop()
        children = value.values() if isinstance(value, dict) else value if isinstance(value, list) else None
        if children is None:
            continue
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in children)
    return deepest


def resolve_inside(root: Path, rel: str) -> Path:
    """The file that ``rel`` names under ``root``; ValueError if it is absolute, uses ``..`` or escapes."""
    pure = PurePosixPath(rel)
    if "\\" in rel or pure.is_absolute() or re.match(r"^[A-Za-z]:", rel):
        raise ValueError(f"path {rel!r} must be relative to the repository root, POSIX style")
    if any(part in ("..", ".") for part in rel.split("/")) or "" in rel.split("/"):
        raise ValueError(f"path {rel!r} must not contain '..', '.' or empty components")
    base = root.resolve()
    target = (base / pure).resolve()
    if not target.is_relative_to(base):
        raise ValueError(f"path {rel!r} leaves the repository (through a symbolic link)")
    return target


@dataclass(frozen=True)
class Registered:
    """What validation needs of a registered scenario: its newest ``version``, whether it is ``randomised``, and
    every version still registered (``versions``; empty means the newest only)."""

    version: int
    randomised: bool
    versions: tuple[int, ...] = ()

    @property
    def live_versions(self) -> tuple[int, ...]:
        return self.versions or (self.version,)


Registry = Mapping[str, Registered]


def registered_scenarios() -> dict[str, Registered]:
    """Scenario name -> :class:`Registered`, from :mod:`auvbench.scenarios`."""
    registered = sorted((scenarios.get(name) for name in scenarios.names()), key=lambda s: s.version)
    versions: dict[str, list[int]] = {}
    for scenario in registered:
        versions.setdefault(scenario.name, []).append(scenario.version)
    return {  # the newest version of each name comes last in the sorted list
        scenario.name: Registered(scenario.version, scenario.randomised, tuple(versions[scenario.name]))
        for scenario in registered
    }


def scenario_name(scenario: Mapping[str, Any]) -> str:
    """The registry name of a result's ``scenario`` block, whose ``id`` is a bare, versioned or gym id."""
    match = GYM_ID.match(scenario["id"])
    return match["name"] if match else scenario["id"]


def gym_id(name: str, version: int) -> str:
    """The Gymnasium id of a scenario at a version, ``auvbench/<Name>-v<version>``."""
    return f"auvbench/{name}-v{version}"


def _check_file(
    root: Path, entry: Mapping[str, Any], where: str, problems: list[str], max_bytes: int = MAX_FILE_BYTES
) -> Path | None:
    try:
        path = resolve_inside(root, entry["path"])
    except ValueError as error:
        problems.append(f"{where}.path: {error}")
        return None
    if not path.is_file():
        problems.append(f"{where}.path: no file {entry['path']!r} in the repository")
        return None
    size = path.stat().st_size
    if size > max_bytes:
        problems.append(f"{where}.path: {entry['path']!r} is {size} bytes, more than the {max_bytes} allowed")
        return None
    actual = sha256_file(path)
    if actual != entry["sha256"]:
        problems.append(f"{where}.sha256: {entry['path']!r} has sha256 {actual}, the submission says {entry['sha256']}")
    return path


def _check_scenario(scenario: Mapping[str, Any], where: str, registry: Registry) -> list[str]:
    problems = []
    name, version = scenario_name(scenario), scenario["version"]
    match = GYM_ID.match(scenario["id"])
    if match and int(match["version"]) != version:
        problems.append(f"{where}.id: {scenario['id']!r} names version {match['version']}, but version is {version}")
    if name not in registry:
        problems.append(
            f"{where}.id: {scenario['id']!r} is not a registered scenario (registered: {', '.join(sorted(registry))})"
        )
    elif version > registry[name].version:
        problems.append(f"{where}.version: {version} is not registered ({name} is at version {registry[name].version})")
    return problems


def _seed_list(seeds: list[int]) -> str:
    return f"{len(seeds)} seeds {seeds[:5]}{' ...' if len(seeds) > 5 else ''}"


def _check_evaluation(result: Mapping[str, Any], where: str, randomised: bool) -> list[str]:
    """The scenario version's canonical protocol (seeds, episodes, deterministic actions) and no env kwarg
    that overrides the registered task."""
    evaluation = result["evaluation"]
    problems = [f"{where}.evaluation.{problem}" for problem in task_overrides(evaluation["env_kwargs"])]
    problems += [
        f"{where}.evaluation.env_kwargs.{key}: {evaluation['env_kwargs'][key]!r}: shapes the env's info only, not a "
        "task: evaluate without it"
        for key in SHAPE_ONLY_KWARGS
        if key in evaluation["env_kwargs"]
    ]
    version = result["scenario"]["version"]
    protocol = canonical_protocol(randomised, version)
    name = f"{scenario_name(result['scenario'])}-v{version}"
    canonical = f"the canonical protocol of {name} is {protocol.describe()}"
    if tuple(evaluation["seeds"]) != protocol.seeds:
        problems.append(
            f"{where}.evaluation.seeds: {_seed_list(evaluation['seeds'])}, but {canonical}; "
            "evaluate without --seeds or --episodes"
        )
    if evaluation["episodes_per_agent"] != len(evaluation["seeds"]):
        problems.append(
            f"{where}.evaluation.episodes_per_agent: {evaluation['episodes_per_agent']}, but "
            f"{where}.evaluation.seeds has {len(evaluation['seeds'])} seeds"
        )
    if evaluation["deterministic"] is not protocol.deterministic:
        problems.append(f"{where}.evaluation.deterministic: {evaluation['deterministic']}, but {canonical}")
    label = evaluation.get("protocol", protocol.name)
    if label != protocol.name:
        problems.append(f"{where}.evaluation.protocol: {label!r}, but {canonical} (protocol {protocol.name!r})")
    return problems


def _layout_seeds(path: Path) -> list[str] | None:
    """The ``layout_seed`` column of a Monitor CSV as text, or None if the log has no such column."""
    with path.open(encoding="utf-8", newline="") as handle:
        handle.readline()  # the '#{json}' comment line
        reader = csv.DictReader(handle)
        if LAYOUT_SEED_COLUMN not in (reader.fieldnames or ()):
            return None
        return [row.get(LAYOUT_SEED_COLUMN) or "" for row in reader]


def check_training_logs(
    root: Path, result: Mapping[str, Any], where: str, randomised: bool
) -> tuple[list[str], str]:
    """The training audit (SPEC §9): problems, and the entry's ``training_audit`` text.

    On a random scenario every Monitor log must record each episode's ``layout_seed``, and none may be a
    held-out test seed. Logs without the column are accepted, and the entry marked unaudited, only at
    version 0 (whose reference runs predate the column); fixed layouts need no audit.
    """
    if not randomised:
        return [], NOT_APPLICABLE
    test_seeds = scenarios.TEST_SEEDS
    problems, unaudited = [], []
    for index, log in enumerate(result["logs"]):
        name = f"{where}.logs[{index}].path"
        try:
            seeds = _layout_seeds(resolve_inside(root, log["path"]))
        except (OSError, ValueError, csv.Error) as error:
            problems.append(f"{name}: {log['path']!r} cannot be read as a Monitor CSV: {error}")
            continue
        if seeds is None:
            unaudited.append(name)
            continue
        for row, text in enumerate(seeds, start=1):
            try:
                seed = int(text)
            except ValueError:
                problems.append(f"{name}: {log['path']!r} episode {row}: layout_seed {text!r} is not an integer")
                break
            if seed in test_seeds:
                problems.append(
                    f"{name}: {log['path']!r} episode {row}: trained on layout seed {seed}, a held-out test "
                    f"seed ({test_seeds.start}-{test_seeds.stop - 1}); train on seeds 0-{test_seeds.start - 1}"
                )
                break
    if unaudited and result["scenario"]["version"] > 0:
        problems += [
            f"{name}: the Monitor log has no '{LAYOUT_SEED_COLUMN}' column; record it with "
            f"Monitor(env, path, info_keywords=('is_success', '{LAYOUT_SEED_COLUMN}'))"
            for name in unaudited
        ]
    return problems, (UNAUDITED if unaudited else AUDITED)


def _check_interval(block: Mapping[str, Any], where: str) -> list[str]:
    # A percentile bootstrap interval need not contain its point estimate, so only its order is checked.
    low, high = block["ci95"]
    return [f"{where}.ci95: [{low}, {high}] has its low end above its high end"] if low > high else []


def _check_protocol(data: Mapping[str, Any], result: Mapping[str, Any], where: str) -> list[str]:
    """A budget names episodes or timesteps; declared episodes are the episodes every Monitor log holds."""
    protocol = data["protocol"]
    if protocol["episodes"] is None:
        if protocol["timesteps"] is None:
            return ["$.protocol: a budget needs episodes or timesteps (or both), got neither"]
        return []
    return [
        f"{where}.logs[{index}].episodes: {log['episodes']}, but $.protocol.episodes says "
        f"{protocol['episodes']} training episodes per run"
        for index, log in enumerate(result["logs"])
        if log["episodes"] != protocol["episodes"]
    ]


def _check_consistency(data: Mapping[str, Any], result: Mapping[str, Any], where: str) -> list[str]:
    metrics = result["metrics"]
    n_runs = metrics["n_runs"]
    problems = []
    try:
        date = datetime.date.fromisoformat(data["date"])
    except ValueError:
        problems.append(f"$.date: {data['date']!r} is not a calendar date (YYYY-MM-DD)")
    else:
        # a day of slack: the submitter's calendar may be ahead of UTC
        latest = datetime.datetime.now(datetime.timezone.utc).date() + datetime.timedelta(days=1)
        if date > latest:
            problems.append(f"$.date: {data['date']!r} is in the future (latest accepted: {latest.isoformat()})")
    problems += _check_protocol(data, result, where)
    if metrics["success_count"] > n_runs:
        problems.append(f"{where}.metrics.success_count: {metrics['success_count']} is more than n_runs = {n_runs}")
    for field, label in (("agents", "agents"), ("logs", "Monitor logs"), ("per_agent", "per-agent records")):
        if len(result[field]) != n_runs:
            problems.append(f"{where}.metrics.n_runs: {n_runs}, but {where}.{field} has {len(result[field])} {label}")
    if len(data["seeds"]) != n_runs:
        problems.append(f"$.seeds: {len(data['seeds'])} seeds {data['seeds']}, but {where}.metrics.n_runs is {n_runs}")
    problems += [  # JSON Schema's "integer" takes 1.0 too
        f"$.seeds[{index}]: {seed!r} is not written as an integer (training seeds are ints: 0, 1, 2)"
        for index, seed in enumerate(data["seeds"])
        if not isinstance(seed, int)
    ]
    for field in ("iqm_final_success", "iqm_return"):
        problems += _check_interval(metrics[field], f"{where}.metrics.{field}")
    seen: dict[str, int] = {}
    for index, agent in enumerate(result["agents"]):
        if agent["sha256"] in seen:
            problems.append(
                f"{where}.agents[{index}].sha256: same file as {where}.agents[{seen[agent['sha256']]}]; "
                "each run needs its own agent"
            )
        seen.setdefault(agent["sha256"], index)
    return problems


def _load_result(root: Path, data: Mapping[str, Any], problems: list[str]) -> tuple[dict[str, Any] | None, str]:
    """The result block, checked against both result schemas, and the prefix its problems are reported under."""
    if "result" in data:
        result, prefix = data["result"], "$.result"
    else:
        path = _check_file(root, data["result_file"], "$.result_file", problems, MAX_RESULT_BYTES)
        if path is None:
            return None, ""
        prefix = f"{data['result_file']['path']}: $"
        try:
            result = load_json(path, MAX_RESULT_BYTES)
        except ValueError as error:
            problems.append(f"{prefix}: {error}")
            return None, prefix
    found = result_problems(result, prefix)
    problems += found
    return (None if found else result), prefix


def validate_submission(path: Path, root: Path, registry: Registry | None = None) -> ValidSubmission:
    """Check one submission file against SPEC §9; return it parsed or raise :class:`InvalidSubmissionError`.

    ``root`` is the repository root every path in the submission is relative to; ``registry`` maps
    scenario names to what is registered now (default: :func:`registered_scenarios`).
    """
    root = Path(root)
    try:
        rel_path = Path(path).resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        raise InvalidSubmissionError(
            str(path), [f"$: the submission is not inside the repository root {root}"]
        ) from None
    try:
        data = load_json(Path(path))
    except (OSError, ValueError) as error:
        raise InvalidSubmissionError(rel_path, [f"$: {error}"]) from None
    problems = schema_problems(data, load_schema("submission"))
    if isinstance(data, dict) and ("result" in data) == ("result_file" in data):
        problems.append("$: needs exactly one of 'result' (embedded) and 'result_file' (a path with its sha256)")
    if problems:
        raise InvalidSubmissionError(rel_path, problems)

    result, where = _load_result(root, data, problems)
    for index, figure in enumerate(data.get("figures", [])):
        _check_file(root, figure, f"$.figures[{index}]", problems)
    if result is None:
        raise InvalidSubmissionError(rel_path, problems)

    registry = registered_scenarios() if registry is None else registry
    for field in ("agents", "logs"):
        for index, entry in enumerate(result[field]):
            _check_file(root, entry, f"{where}.{field}[{index}]", problems)
    problems += _check_scenario(result["scenario"], f"{where}.scenario", registry)
    name = scenario_name(result["scenario"])
    randomised = name in registry and registry[name].randomised
    problems += _check_evaluation(result, where, randomised)
    problems += _check_consistency(data, result, where)
    audit_problems, audit = check_training_logs(root, result, where, randomised) if not problems else ([], "")
    problems += audit_problems
    if problems:
        raise InvalidSubmissionError(rel_path, problems)
    return ValidSubmission(
        rel_path=rel_path,
        sha256=sha256_file(Path(path)),
        data=data,
        result=result,
        scenario_name=name,
        current_version=registry[name].version,
        training_audit=audit,
        registered_versions=registry[name].live_versions,
    )
