"""Speed benchmarks of auvbench against well-known peers (docs/speed.md): ``pytest benchmarks`` and
``python -m benchmarks.report``."""
