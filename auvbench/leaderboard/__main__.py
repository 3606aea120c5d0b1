"""``python -m auvbench.leaderboard validate|verify|build|check`` (SPEC §9).

- ``validate FILE...``: schema, files and sha256, registered scenario version, consistent metrics.
- ``verify FILE...``: validate, then re-evaluate the agents and logs and compare with the claims.
- ``build``: regenerate ``leaderboard/leaderboard.json``, the table in ``leaderboard/README.md`` and
  ``leaderboard/index.html`` from ``leaderboard/submissions/*.json`` (re-evaluating every entry).
- ``check``: validate every submission and fail if any generated file differs from what ``build`` makes.

Exit status 0 on success, 1 when a check fails (one line per problem on stderr), 2 on a usage error.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from auvbench.leaderboard.build import BuildError, plan, stale_outputs, write_outputs
from auvbench.leaderboard.validate import InvalidSubmissionError, validate_submission
from auvbench.leaderboard.verify import reevaluate, verify_submission


def _fail(lines: Sequence[str]) -> int:
    for line in lines:
        print(line, file=sys.stderr)
    return 1


def _validate(files: Sequence[Path], root: Path, verify: bool) -> int:
    problems = []
    for path in files:
        try:
            submission = validate_submission(path, root)
        except InvalidSubmissionError as error:
            problems += [f"{error.source}: {line}" for line in error.problems]
            continue
        if not verify:
            print(
                f"valid: {submission.rel_path} ({submission.result['scenario']['id']}, "
                f"{submission.result['metrics']['n_runs']} runs)"
            )
            continue
        outcome = verify_submission(submission, root, reevaluate)
        if outcome.verified:
            print(f"verified: {submission.rel_path}: {outcome.summary()}")
        else:
            problems += [f"{submission.rel_path}: not verified: {line}" for line in outcome.differences]
    return _fail(problems) if problems else 0


def _build(root: Path, write: bool, verify: bool) -> int:
    try:
        result = plan(root, evaluator=reevaluate if verify else None)
    except BuildError as error:
        return _fail(error.problems)
    if write:
        write_outputs(root, result.outputs)
        print(f"built {len(result.leaderboard['entries'])} entries: " + ", ".join(result.outputs))
        return 0
    stale = stale_outputs(root, result.outputs)
    if stale:
        return _fail(stale)
    print(f"leaderboard up to date: {len(result.leaderboard['entries'])} entries")
    return 0


def parser() -> argparse.ArgumentParser:
    """The command-line interface."""
    main_parser = argparse.ArgumentParser(prog="python -m auvbench.leaderboard", description=__doc__.split("\n")[0])
    commands = main_parser.add_subparsers(dest="command", required=True)
    for name, text in (
        ("validate", "check submission files"),
        ("verify", "validate and re-evaluate submissions"),
    ):
        sub = commands.add_parser(name, help=text, description=text)
        sub.add_argument("files", nargs="+", type=Path, help="submission JSON files")
    build = commands.add_parser("build", help="regenerate the leaderboard files from the submissions")
    build.add_argument(
        "--no-verify",
        action="store_true",
        help="skip re-evaluation: every entry is marked not verified (for a quick local look)",
    )
    commands.add_parser("check", help="fail if the generated leaderboard files are not what build produces")
    for sub in commands.choices.values():
        sub.add_argument(
            "--root",
            type=Path,
            default=Path("."),
            help="repository root that every submission path is relative to (default: .)",
        )
    return main_parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; returns the exit status."""
    args = parser().parse_args(argv)
    if args.command in ("validate", "verify"):
        return _validate(args.files, args.root, verify=args.command == "verify")
    if args.command == "build":
        return _build(args.root, write=True, verify=not args.no_verify)
    return _build(args.root, write=False, verify=True)


if __name__ == "__main__":
    sys.exit(main())
