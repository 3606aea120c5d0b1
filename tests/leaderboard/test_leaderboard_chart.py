"""The per-scenario chart of ``leaderboard/index.html`` (:mod:`auvbench.leaderboard.chart`) as text: where the
points, whiskers and reference lines go, and what the legend says is missing."""

from __future__ import annotations

from auvbench.leaderboard.chart import Point, legend, success_chart, x

LINES = {
    "blind_route": 0.029,
    "blind_route_name": "bend 0.5 -10 m",
    "privileged_controller": 0.999,
    "n_test_seeds": 1000,
}


def test_points_whiskers_and_reference_lines_sit_at_their_rates():
    points = [Point("ET-SAC-ERE", "", 0.8, (0.7, 0.9), 10), Point("ET-SAC-ERE", "observation=blind", 0.03, None, 1)]
    svg = success_chart(points, LINES, "Held-out success on auvbench/RandomStatic-v1", "chart-RandomStatic-v1")
    assert x(0.0) == "1.00%" and x(1.0) == "99.00%" and x(0.5) == "50.00%" and x(1.5) == "99.00%"
    assert svg.count('<g class="point"') == 2
    assert f'<line class="ci" x1="{x(0.7)}" x2="{x(0.9)}"' in svg  # the sighted entry's whisker
    assert svg.count('class="ci"') == 3  # its whisker and two caps; the single run has none
    assert '<g class="ref blind" data-rate="0.029"><line x1="3.84%" x2="3.84%"' in svg
    assert '<g class="ref privileged" data-rate="0.999"><line x1="98.90%" x2="98.90%"' in svg
    assert "80.0% [70.0, 90.0] · 10 runs" in svg and "3.0% · 1 run<" in svg  # run counts differ: shown
    assert "no whisker: a single run" in legend(points, LINES, randomised=True, main_track=True)


def test_an_empty_main_track_chart_keeps_its_reference_lines():
    svg = success_chart([], LINES, "t", "c")
    assert "No ranked entries yet" in svg and svg.count('<g class="ref ') == 2
    assert "not measured" in legend([], None, randomised=True, main_track=True)
    assert success_chart([], None, "t", "c").count('<g class="ref ') == 0
    text = legend(
        [Point("A", "", 1.0, (1.0, 1.0), 3, successes=3)], None, randomised=False, main_track=False, uncharted=2
    )
    assert "share of runs whose final policy succeeds" in text and "2 unranked (unverified) entries not charted" in text
