"""Atomic file writes: nothing a user saved is half-written or silently lost."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def current_umask() -> int:
    """The process's file-creation mask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and :func:`os.replace`.

    The file gets the permissions a plain ``open`` would give it (``mkstemp`` makes it owner-only).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
        os.chmod(temporary, 0o666 & ~current_umask())
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def write_atomic_bytes(path: str | Path, data: bytes, *, replace: bool = True) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then move it into place.

    With ``replace=False`` an existing ``path`` is never replaced: the temporary file is hard-linked to ``path``,
    which fails with :class:`FileExistsError` if ``path`` exists (also when it appears while writing). Permissions
    as :func:`write_atomic` gives them.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o666 & ~current_umask())
        if replace:
            os.replace(temporary, path)
            return
        try:
            os.link(temporary, path)
        except FileExistsError:
            raise FileExistsError(f"{path} exists; not replaced") from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    os.unlink(temporary)


def _temporary_pattern(path: Path) -> str:
    return f".{path.name}.*.tmp"


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """Delete the temporary files a killed :func:`write_atomic` of ``path`` left behind; the ones removed."""
    path = Path(path)
    stale = sorted(path.parent.glob(_temporary_pattern(path))) if path.parent.is_dir() else []
    for temporary in stale:
        temporary.unlink(missing_ok=True)
    return stale


def write_atomic_many(files: dict[Path, str]) -> None:
    """Write several files so that none is replaced before all are written: every text goes to a temporary
    file next to its target first, then each is moved into place with :func:`os.replace` (back to back; a
    file system has no rename of several files at once). On any failure every temporary file is removed and
    no target has changed; temporaries left by an earlier killed run are removed first."""
    temporaries: list[tuple[str, Path]] = []
    try:
        for path, text in files.items():
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            remove_stale_temporaries(path)
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            temporaries.append((temporary, path))
            with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
                stream.write(text)
            os.chmod(temporary, 0o666 & ~current_umask())
        for temporary, path in temporaries:
            os.replace(temporary, path)
    except BaseException:
        for temporary, _ in temporaries:
            Path(temporary).unlink(missing_ok=True)
        raise
