"""The speed report writes its table between the markers of each file it is given, and nothing else."""

from __future__ import annotations

import pytest

from benchmarks.report import END_MARKER, START_MARKER, update


def test_update_replaces_only_the_table_between_the_markers(tmp_path):
    page = tmp_path / "speed.md"
    page.write_text(f"# Speed\n\nbefore\n{START_MARKER}\n| old |\n{END_MARKER}\nafter\n")
    update(page, "| new |")
    assert page.read_text() == f"# Speed\n\nbefore\n{START_MARKER}\n| new |\n{END_MARKER}\nafter\n"
    assert [p.name for p in tmp_path.iterdir()] == ["speed.md"]  # written atomically: no temporary left


def test_update_refuses_a_file_without_the_markers_and_leaves_it_as_it_was(tmp_path):
    page = tmp_path / "README.md"
    page.write_text("no table here\n")
    with pytest.raises(ValueError, match="lacks the markers"):
        update(page, "| new |")
    assert page.read_text() == "no table here\n"
