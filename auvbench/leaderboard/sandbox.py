"""Re-evaluation in a child process with a memory and a time limit (SPEC §9: evaluation is bounded).

``verify``, ``build`` and ``check`` re-evaluate untrusted agents. The loader bounds what it reads, and each
submission is also scored in its own Python process whose address space is capped with
``resource.setrlimit(RLIMIT_AS)`` (:data:`MEMORY_LIMIT_BYTES`) and whose wall-clock time is capped by the
parent (:data:`TIME_LIMIT_SECONDS`, with ``RLIMIT_CPU`` as a backstop). Exceeding either, or the child dying
in any other way, raises :class:`SandboxError` with the reason in one line; :func:`verify_submission` turns
it into a failed verification, never a crash of the build.

The child runs ``python -m auvbench.leaderboard.sandbox MODULE:FUNCTION``: it reads ``{"args": [...]}`` as
JSON on stdin, calls the function with them and writes ``{"value": ...}`` (or ``{"error": ...}``) as JSON on
stdout, plus its peak resident memory (``peak_rss_bytes``), so limits can be measured, not guessed.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import resource
import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

MEMORY_LIMIT_BYTES = 2 * 2**30
"""Address space of a re-evaluation (torch, numba and the evaluator take about 1 GiB of it)."""
VERIFY_WORKERS = max(1, min(2, os.cpu_count() or 1))
"""Sandboxed re-evaluations ``check`` and ``build`` run at once: one single-threaded child per core, at most two
(each may take ``MEMORY_LIMIT_BYTES``)."""
TIME_LIMIT_SECONDS = 600.0
"""Wall-clock time of a re-evaluation (the reference entries take a few seconds each)."""
REEVALUATE = "auvbench.leaderboard.verify:reevaluate"
_OUT_OF_MEMORY = ("can't allocate memory", "cannot allocate memory", "out of memory", "std::bad_alloc")


class SandboxError(RuntimeError):
    """The sandboxed call did not return a value; the message is the one-line reason."""


@dataclass(frozen=True)
class Limits:
    """What a sandboxed call may use: ``memory_bytes`` of address space and ``seconds`` of wall-clock time."""

    memory_bytes: int = MEMORY_LIMIT_BYTES
    seconds: float = TIME_LIMIT_SECONDS

    def describe_memory(self) -> str:
        return f"{self.memory_bytes / 2**30:g} GiB"


@dataclass(frozen=True)
class Outcome:
    """A sandboxed call's return ``value`` and the child's ``peak_rss_bytes``."""

    value: Any
    peak_rss_bytes: int


def _set_limits(limits: Limits) -> None:
    """In the child, before it executes Python: cap its address space and CPU time. A system that cannot cap
    the address space (macOS refuses ``RLIMIT_AS``) keeps the time limit only; CI runs on Linux, which can."""
    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_AS, (limits.memory_bytes, limits.memory_bytes))
    cpu = int(limits.seconds) + 5
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))


def _child_env() -> dict[str, str]:
    """The parent's environment, with this auvbench first on the path (the child runs the same code) and one
    intra-op thread for torch (a small MLP: extra threads only cost memory and time)."""
    env = dict(os.environ)
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH", "")) if p)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _signal_name(returncode: int) -> str:
    try:
        return signal.Signals(-returncode).name
    except ValueError:
        return f"signal {-returncode}"


def call(target: str, args: Sequence[Any], limits: Limits = Limits(), cwd: Path | None = None) -> Outcome:
    """Call ``target`` (``"module:function"``) with JSON ``args`` in a limited child process.

    Raises:
        SandboxError: the memory or time limit was exceeded, the function raised, or the child died.
    """
    command = [sys.executable, "-m", "auvbench.leaderboard.sandbox", target]
    try:
        completed = subprocess.run(
            command,
            input=json.dumps({"args": list(args)}),
            capture_output=True,
            text=True,
            timeout=limits.seconds,
            cwd=cwd,
            env=_child_env(),
            preexec_fn=lambda: _set_limits(limits),
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise SandboxError(f"time limit of {limits.seconds:g} s exceeded") from None
    try:
        answer = json.loads(completed.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        answer = None
    if isinstance(answer, dict) and "value" in answer:
        return Outcome(answer["value"], int(answer.get("peak_rss_bytes", 0)))
    if isinstance(answer, dict) and "error" in answer:
        raise SandboxError(str(answer["error"]))
    if completed.returncode < 0:
        name = _signal_name(completed.returncode)
        reason = "CPU time limit exceeded" if name == "SIGXCPU" else f"killed by {name}"
        raise SandboxError(f"re-evaluation process {reason} (limits: {limits.describe_memory()}, {limits.seconds:g} s)")
    last = (completed.stderr.strip().splitlines() or ["no output"])[-1]
    if any(text in last.lower() for text in _OUT_OF_MEMORY) or "MemoryError" in last:
        raise SandboxError(f"memory limit of {limits.describe_memory()} exceeded")
    raise SandboxError(f"re-evaluation process exited with status {completed.returncode}: {last[:300]}")


def sandboxed_reevaluate(result: Mapping[str, Any], root: Path, limits: Limits = Limits()) -> dict[str, Any]:
    """:func:`auvbench.leaderboard.verify.reevaluate` in a limited child process (an ``Evaluator``)."""
    return call(REEVALUATE, [dict(result), str(Path(root).resolve())], limits, cwd=Path(root)).value


def _reason(error: BaseException, limits_text: str) -> str:
    text = " ".join(str(error).split())
    if isinstance(error, MemoryError) or any(t in text.lower() for t in _OUT_OF_MEMORY):
        return f"memory limit of {limits_text} exceeded"
    return text or type(error).__name__


def _peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def main(argv: Sequence[str] | None = None) -> int:
    """The child: call the target named on the command line with the args read from stdin."""
    [target] = sys.argv[1:] if argv is None else argv
    limit = resource.getrlimit(resource.RLIMIT_AS)[0]
    limits_text = "no" if limit == resource.RLIM_INFINITY else Limits(memory_bytes=limit).describe_memory()
    try:
        module, _, name = target.partition(":")
        function = getattr(importlib.import_module(module), name)
        value = function(*json.loads(sys.stdin.read())["args"])
        answer = {"value": value, "peak_rss_bytes": _peak_rss_bytes()}
    except BaseException as error:  # the child's boundary: every failure is reported to the parent in one line
        answer = {"error": _reason(error, limits_text), "peak_rss_bytes": _peak_rss_bytes()}
    sys.stdout.write("\n" + json.dumps(answer) + "\n")
    return 0 if "value" in answer else 1


if __name__ == "__main__":
    sys.exit(main())
