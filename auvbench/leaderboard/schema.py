"""The versioned JSON Schemas of the leaderboard (SPEC §9) and one-line error messages for them.

``submission.schema.json`` describes a file in ``leaderboard/submissions/``; ``leaderboard.schema.json``
describes the generated ``leaderboard/leaderboard.json``. Both carry ``schema_version``; a change to either
bumps it and CONTRIBUTING.md says what changed.
"""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any

from jsonschema import Draft202012Validator
from jsonschema.exceptions import ValidationError

SUBMISSION_SCHEMA_VERSION = 1
LEADERBOARD_SCHEMA_VERSION = 3
MAX_MESSAGE_CHARS = 240


@cache
def load_schema(name: str) -> dict[str, Any]:
    """The schema ``name`` ("submission" or "leaderboard"), checked against its meta-schema."""
    text = resources.files(__package__).joinpath(f"{name}.schema.json").read_text(encoding="utf-8")
    schema = json.loads(text)
    Draft202012Validator.check_schema(schema)
    return schema


def result_schema() -> dict[str, Any]:
    """The submission schema's view of the evaluator's result block (its ``$defs/result``)."""
    submission = load_schema("submission")
    return {"$ref": "#/$defs/result", "$defs": submission["$defs"]}


@cache
def evaluator_result_schema() -> dict[str, Any]:
    """The evaluator's own JSON Schema of its result (``auvbench/evaluate/result.schema.json``)."""
    from auvbench.evaluate.result import load_schema as load_result_schema  # the evaluator owns the format

    return load_result_schema()


def result_problems(result: Any, prefix: str) -> list[str]:
    """Violations of the evaluator's result schema, then of the leaderboard's stricter view of it
    (a git commit, a sha256 for every agent, repository paths, non-negative distances), each line once."""
    lines = schema_problems(result, evaluator_result_schema(), prefix)
    lines += schema_problems(result, result_schema(), prefix)
    return list(dict.fromkeys(lines))


def _message(error: ValidationError) -> str:
    message = error.message
    if len(message) > MAX_MESSAGE_CHARS:
        message = message[: MAX_MESSAGE_CHARS - 3] + "..."
    return message


def _specific(error: ValidationError) -> list[ValidationError]:
    """For an ``anyOf``/``oneOf`` failure, the failures inside the branches whose type matched (so
    ``[-1.0]`` against "number or list of numbers >= 0" names ``[0]``); else the error itself."""
    if error.validator in ("anyOf", "oneOf") and error.context:
        inner = [sub for sub in error.context if sub.validator != "type"]
        if inner:
            return [leaf for sub in inner for leaf in _specific(sub)]
    return [error]


def schema_problems(instance: Any, schema: dict[str, Any], prefix: str = "$") -> list[str]:
    """Every violation of ``schema`` by ``instance``, one line each: ``<json path>: <message>``.

    ``prefix`` replaces the leading ``$`` of each path, so errors inside an embedded block can be reported
    at their place in the enclosing file (e.g. ``$.result``).
    """
    validator = Draft202012Validator(schema)
    errors = [leaf for error in validator.iter_errors(instance) for leaf in _specific(error)]
    errors.sort(key=lambda e: (list(map(str, e.absolute_path)), e.message))
    return [f"{prefix}{error.json_path[1:]}: {_message(error)}" for error in errors]
