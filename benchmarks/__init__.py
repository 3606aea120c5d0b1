"""Speed benchmarks of auvbench against well-known peers (issue 8): ``pytest benchmarks`` and
``python -m benchmarks.report``."""
