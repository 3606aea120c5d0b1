"""Evaluation of agents on auvbench scenarios (SPEC §7): ``python -m auvbench.evaluate``.

* :func:`evaluate_policy` scores any ``obs -> action`` callable on a scenario;
* :func:`evaluate_agent_files` runs the CLI's whole evaluation of agent files (``agents``);
* :func:`load_agent` loads an SB3 agent zip without unpickling it (``loading``), or an ONNX policy after checking
  its graph (``onnx_agent``, the ``onnx`` extra);
* :func:`build_result` turns evaluations and Monitor logs into the result JSON (``result``);
* ``plots`` draws the paper's figures from a result (needs the ``plot`` extra).
"""

from auvbench.evaluate.agents import evaluate_agent_files
from auvbench.evaluate.loading import AgentLoadError, LoadedAgent, load_agent
from auvbench.evaluate.result import build_result, write_result
from auvbench.evaluate.rollout import AgentEvaluation, evaluate_policy

__all__ = [
    "AgentEvaluation",
    "AgentLoadError",
    "LoadedAgent",
    "build_result",
    "evaluate_agent_files",
    "evaluate_policy",
    "load_agent",
    "write_result",
]
