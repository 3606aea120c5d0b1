"""The result JSON: contents, schema, stable and atomic writing (SPEC §7)."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from helpers import constant_evaluation, controller_evaluation, three_logs

from auvbench.evaluate.result import AgentInfo, build_result, dumps_result, load_schema, write_result


@pytest.fixture(scope="module")
def multi_evaluations():
    return [
        controller_evaluation("MultiObstacle-v0"),
        constant_evaluation("MultiObstacle-v0", 0.0),
        constant_evaluation("MultiObstacle-v0", 0.3),
    ]


AGENTS = [
    AgentInfo("runs/ctrl/agent.zip", "a" * 64, "sac"),
    AgentInfo("runs/zero/agent.zip", None, "sac"),
    AgentInfo("runs/turn/agent.zip", None, "sac"),
]


def test_result_metrics(multi_evaluations, tmp_path) -> None:
    result = json.loads(dumps_result(build_result(multi_evaluations, AGENTS, three_logs(tmp_path))))
    jsonschema.validate(result, load_schema())
    m = result["metrics"]
    finals = [p["final_success"] for p in result["per_agent"]]
    assert finals == [1.0, 0.0, 0.0]  # the controller succeeds, straight ahead collides, constant turn leaves
    assert [p["collision_rate"] for p in result["per_agent"]] == [0.0, 1.0, 0.0]
    assert result["per_agent"][2]["out_of_bounds_rate"] == 1.0
    assert (m["n_runs"], m["success_count"]) == (3, 1)
    assert m["iqm_final_success"]["value"] == pytest.approx(1 / 3, abs=1e-6)  # 3 runs: IQM is the mean
    # a resample holds k of the one success with P(k = 3) = 1/27 > 2.5%, so the CI spans [0, 1]
    assert m["iqm_final_success"]["ci95"] == [0.0, 1.0]
    per_obstacle = np.mean([p["min_distance"] for p in result["per_agent"]], axis=0)
    np.testing.assert_allclose(m["mean_min_distance"], per_obstacle, atol=2e-6)
    assert [log["steps_to_convergence"] for log in result["logs"]] == [0, 35, None]
    assert m["median_steps_to_convergence"] == 35
    assert result["logs"][1]["total_steps"] == 5 * 7 + 20 * 10
    curve = m["learning_curve"]
    assert curve["episodes"][0] == 1 and len(curve["episodes"]) == 25  # the shortest run
    assert curve["mean"][0] == pytest.approx((0.1 - 0.4 - 0.4) / 3, abs=1e-6)
    assert result["scenario"] == {
        **result["scenario"],
        "id": "auvbench/MultiObstacle-v0",
        "version": 0,
        "randomised": False,
    }
    assert result["evaluation"] == {
        "seeds": [10_000],
        "episodes_per_agent": 1,
        "deterministic": True,
        "env_kwargs": {},
        "protocol": "test-seed-10000",
    }
    trajectory = result["per_agent"][0]["episodes"][0]["trajectory"]
    assert trajectory["positions"][0] == [0.0, 0.0]
    assert len(trajectory["obstacle_distances"]) == result["per_agent"][0]["episodes"][0]["episode_length"] + 1


def test_random_scenario_result_has_no_per_obstacle_means() -> None:
    evaluations = [constant_evaluation("RandomStatic-v0", r, n_episodes=3) for r in (0.0, 0.1)]
    result = json.loads(dumps_result(build_result(evaluations, AGENTS[:2])))
    jsonschema.validate(result, load_schema())
    assert result["metrics"]["mean_min_distance"] is None
    assert result["per_agent"][0]["min_distance"] is None
    assert isinstance(result["metrics"]["mean_min_clearance"], float)
    assert result["scenario"]["layout"] is None
    assert all(e["trajectory"] is None for p in result["per_agent"] for e in p["episodes"])
    assert result["metrics"]["learning_curve"] is None and result["logs"] == []
    assert result["evaluation"]["seeds"] == [10_000, 10_001, 10_002]


def test_dumps_is_stable_sorted_and_rounded(multi_evaluations) -> None:
    result = build_result(multi_evaluations[:1], AGENTS[:1])
    text = dumps_result(result)
    assert text == dumps_result(build_result(multi_evaluations[:1], AGENTS[:1]))
    assert list(json.loads(text)) == sorted(json.loads(text))
    decimals = [
        len(token.split(".")[1].rstrip(",]"))
        for token in text.split()
        if "." in token and token.rstrip(",]").replace(".", "").replace("-", "").isdigit()
    ]
    assert decimals and max(decimals) <= 6


def test_non_finite_numbers_are_refused(multi_evaluations) -> None:
    result = build_result(multi_evaluations[:1], AGENTS[:1])
    result["metrics"]["mean_min_clearance"] = float("nan")
    with pytest.raises(ValueError, match="non-finite number: nan"):
        dumps_result(result)


def test_write_is_atomic(multi_evaluations, tmp_path) -> None:
    path = tmp_path / "out" / "result.json"
    write_result(build_result(multi_evaluations[:1], AGENTS[:1]), path)
    assert json.loads(path.read_text())["schema_version"] == 1
    assert [p.name for p in path.parent.iterdir()] == ["result.json"]


def test_evaluations_must_agree(multi_evaluations) -> None:
    other = constant_evaluation("SingleObstacle-v0", 0.0)
    with pytest.raises(ValueError, match="evaluation 1 differs from evaluation 0 in scenario"):
        build_result([multi_evaluations[0], other], AGENTS[:2])
    with pytest.raises(ValueError, match="2 agents for 1 evaluations"):
        build_result(multi_evaluations[:1], AGENTS[:2])
