"""Tables in the README are generated from code; these tests keep them from drifting."""

from pathlib import Path

from auvbench.scenarios.table import scenario_table

README = Path(__file__).resolve().parents[1] / "README.md"


def _between(text: str, start: str, end: str) -> str:
    head = text.index(start)
    return text[text.index("\n", head) + 1 : text.index(end)].strip()


def test_readme_scenario_table_is_generated():
    text = README.read_text()
    assert _between(text, "<!-- scenario-table:start", "<!-- scenario-table:end") == scenario_table()


def test_readme_speed_table_is_the_generated_one():
    """The README shows the table ``python -m benchmarks.report --update docs/speed.md --update README.md`` wrote."""
    speed = (README.parent / "docs" / "speed.md").read_text()
    marker_start, marker_end = "<!-- speed-table:start", "<!-- speed-table:end"
    assert _between(README.read_text(), marker_start, marker_end) == _between(speed, marker_start, marker_end)


def test_readme_reference_table_is_the_one_in_the_reproduction_report():
    """``python -m baselines.report`` writes the same table of successes into both files."""
    report = (README.parent / "docs" / "reproduction.md").read_text()
    marker_start, marker_end = "<!-- reference-table:start", "<!-- reference-table:end"
    table = _between(report, marker_start, marker_end)
    assert "| ET-SAC-ERE |" in table
    assert _between(README.read_text(), marker_start, marker_end) == table
