"""``python -m auvbench.leaderboard new|validate|verify|build|check`` (SPEC §9).

- ``new RESULT ...``: write a submission file around an evaluator result (sha256 computed), then validate it;
  an existing file is replaced only with ``--force``.
- ``validate FILE...``: schema, files and sha256, registered scenario version, consistent metrics.
- ``verify FILE...``: validate, then re-evaluate the agents and logs and compare with the claims.
- ``build``: regenerate ``leaderboard/leaderboard.json``, the table in ``leaderboard/README.md`` and
  ``leaderboard/index.html`` from ``leaderboard/submissions/*.json`` (re-evaluating every entry).
- ``check``: validate and re-evaluate every submission; fail if any current entry does not verify (with its
  reason) or any generated file differs from what ``build`` makes (another CPU's trajectory values within the
  verification's tolerance excepted, :func:`auvbench.leaderboard.build.stale_outputs`). This is what CI runs.

Re-evaluation runs each submission in a child process with a memory and a time limit
(:mod:`auvbench.leaderboard.sandbox`).

Exit status 0 on success, 1 when a check fails (one line per problem on stderr), 2 on a usage error.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from auvbench.files import write_atomic_bytes
from auvbench.leaderboard.build import (
    BuildError,
    agents_in_other_submissions,
    dump_json,
    plan,
    stale_outputs,
    unverified,
    write_outputs,
)
from auvbench.leaderboard.sandbox import VERIFY_WORKERS, sandboxed_reevaluate
from auvbench.leaderboard.submit import new_submission
from auvbench.leaderboard.validate import InvalidSubmissionError, validate_submission
from auvbench.leaderboard.verify import verify_submission


def _fail(lines: Sequence[str]) -> int:
    for line in lines:
        print(line, file=sys.stderr)
    return 1


def _validate(files: Sequence[Path], root: Path, verify: bool) -> int:
    problems, submissions = [], []
    for path in files:
        try:
            submissions.append(validate_submission(path, root))
        except InvalidSubmissionError as error:
            problems += [f"{error.source}: {line}" for line in error.problems]
    shared = agents_in_other_submissions(submissions, root)
    problems += shared
    for submission in submissions:
        if any(line.startswith(f"{submission.rel_path}: ") for line in shared):
            continue
        if not verify:
            print(
                f"valid: {submission.rel_path} ({submission.result['scenario']['id']}, "
                f"{submission.result['metrics']['n_runs']} runs)"
            )
            continue
        outcome = verify_submission(submission, root, sandboxed_reevaluate)
        if outcome.verified:
            print(f"verified: {submission.rel_path}: {outcome.summary()}")
        else:
            problems += [f"{submission.rel_path}: not verified: {line}" for line in outcome.differences]
    return _fail(problems) if problems else 0


def _build(root: Path, write: bool, verify: bool) -> int:
    try:
        result = plan(root, evaluator=sandboxed_reevaluate if verify else None, workers=VERIFY_WORKERS)
    except BuildError as error:
        return _fail(error.problems)
    failed = unverified(result.leaderboard) if verify else []
    count = len(result.leaderboard["entries"])
    if write:
        write_outputs(root, result.outputs)
        print(f"built {count} entries: " + ", ".join(result.outputs))
        return _fail([f"{line} (listed unranked)" for line in failed]) if failed else 0
    problems = failed + stale_outputs(root, result.outputs)
    if problems:
        return _fail(problems)
    print(f"leaderboard up to date: {count} entries, every current entry verified")
    return 0


def _link(text: str) -> tuple[str, str]:
    label, equals, url = text.partition("=")
    if not equals or not label or not url:
        raise argparse.ArgumentTypeError(f"--link: expected LABEL=URL, got {text!r}")
    return label, url


def _new(args: argparse.Namespace) -> int:
    try:
        data = new_submission(
            args.result, args.root, method=args.method, submitter=args.submitter, contact=args.contact,
            seeds=args.seeds, episodes=args.episodes, timesteps=args.timesteps, figures=args.figures,
            links=args.link, description=args.description,
        )  # fmt: skip
    except (OSError, ValueError) as error:
        return _fail([f"new: {error}"])
    try:  # a submission file the user edited by hand is never replaced without --force
        write_atomic_bytes(args.out, dump_json(data).encode("utf-8"), replace=args.force)
    except FileExistsError:
        return _fail([f"new: {args.out} exists; give --force to replace it"])
    print(f"wrote {args.out}")
    return _validate([args.out], args.root, verify=False)


def _add_new(commands: argparse._SubParsersAction) -> None:
    new = commands.add_parser("new", help="write a submission file around an evaluator result")
    new.add_argument("result", type=Path, help="result.json written by python -m auvbench.evaluate")
    new.add_argument("--out", type=Path, required=True, help="the submission file, leaderboard/submissions/NAME.json")
    new.add_argument("--force", action="store_true", help="replace --out if it exists (default: refuse)")
    new.add_argument("--method", required=True, help="method name (letters, digits, space . _ + ( ) -)")
    new.add_argument("--description", help="one paragraph on the method")
    new.add_argument("--submitter", required=True, help="your name")
    new.add_argument("--contact", required=True, help="e-mail address or code-hosting handle")
    new.add_argument("--seeds", type=int, nargs="+", required=True, help="the training seed of each run, in order")
    new.add_argument("--episodes", type=int, help="training episodes per run (500: the paper's protocol)")
    new.add_argument("--timesteps", type=int, help="training timesteps per run, if the budget was in steps")
    new.add_argument("--figures", type=Path, nargs="*", default=[], help="PNG/SVG figures (evaluate --plots)")
    new.add_argument("--link", type=_link, action="append", default=[], metavar="LABEL=URL", help="repeatable")


def parser() -> argparse.ArgumentParser:
    """The command-line interface."""
    main_parser = argparse.ArgumentParser(
        prog="python -m auvbench.leaderboard",
        description="The auvbench leaderboard (SPEC §9): write, validate, verify, build and check submissions. "
        "CONTRIBUTING.md says how to submit.",
    )
    commands = main_parser.add_subparsers(dest="command", required=True)
    _add_new(commands)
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
    commands.add_parser(
        "check",
        help="what CI runs: fail if an entry does not verify or the generated files are not what build produces",
    )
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
    if args.command == "new":
        return _new(args)
    if args.command in ("validate", "verify"):
        return _validate(args.files, args.root, verify=args.command == "verify")
    if args.command == "build":
        return _build(args.root, write=True, verify=not args.no_verify)
    return _build(args.root, write=False, verify=True)


if __name__ == "__main__":
    sys.exit(main())
