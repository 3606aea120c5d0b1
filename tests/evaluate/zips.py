"""Helpers that craft agent zips for the loading tests."""

from __future__ import annotations

import base64
import json
import pickle
import zipfile
from pathlib import Path
from typing import Any


class FileCreator:
    """A pickle payload that creates ``target`` when unpickled (the attack SB3's ``load`` is open to)."""

    def __init__(self, target: Path) -> None:
        self.target = str(target)

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        return exec, (f"open({self.target!r}, 'w').close()",)


def payload(target: Path) -> bytes:
    return pickle.dumps(FileCreator(target))


def read_data(path: Path) -> dict[str, Any]:
    with zipfile.ZipFile(path) as archive:
        return json.loads(archive.read("data"))


def rewrite_zip(
    source: Path, destination: Path, data: dict[str, Any] | None = None, members: dict[str, bytes | None] | None = None
) -> Path:
    """Copy an agent zip, replacing the ``data`` JSON and/or members (None drops a member)."""
    members = dict(members or {})
    if data is not None:
        members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(destination, "w") as dst:
        for name in src.namelist():
            if name not in members:
                dst.writestr(name, src.read(name))
        for name, content in members.items():
            if content is not None:
                dst.writestr(name, content)
    return destination


def poison_serialized_fields(data: dict[str, Any], target: Path) -> dict[str, Any]:
    """``data`` with every ``:serialized:`` payload replaced by one that creates ``target``."""
    evil = base64.b64encode(payload(target)).decode()
    return {
        key: {**value, ":serialized:": evil} if isinstance(value, dict) and ":serialized:" in value else value
        for key, value in data.items()
    }
