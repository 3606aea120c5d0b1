"""Atomic writes of bytes: the file appears whole or not at all, and an existing file is kept unless replaced."""

from __future__ import annotations

import pytest

from auvbench.files import write_atomic_bytes


def test_write_atomic_bytes_replaces_only_when_asked(tmp_path) -> None:
    path = tmp_path / "sub" / "policy.onnx"
    write_atomic_bytes(path, b"first", replace=False)
    assert path.read_bytes() == b"first"
    with pytest.raises(FileExistsError, match=r"policy\.onnx exists; not replaced"):
        write_atomic_bytes(path, b"second", replace=False)
    assert path.read_bytes() == b"first"
    write_atomic_bytes(path, b"third")
    assert path.read_bytes() == b"third"
    assert [p.name for p in path.parent.iterdir()] == ["policy.onnx"]  # no temporary file left behind
