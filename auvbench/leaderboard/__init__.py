"""The auvbench leaderboard (SPEC §9): submissions checked by code, results generated from them.

``python -m auvbench.leaderboard validate|verify|build|check`` (see ``--help``); the same steps as functions:
:func:`validate_submission`, :func:`verify_submission`, :func:`build_leaderboard`. CONTRIBUTING.md at the
repository root says how to submit.
"""

from auvbench.leaderboard.build import BuildError, build_leaderboard
from auvbench.leaderboard.validate import InvalidSubmissionError, ValidSubmission, validate_submission
from auvbench.leaderboard.verify import Verification, verify_submission

__all__ = [
    "BuildError",
    "InvalidSubmissionError",
    "ValidSubmission",
    "Verification",
    "build_leaderboard",
    "validate_submission",
    "verify_submission",
]
