# Pull requests (leaderboard submissions and code): the commands of .ci/run, then the leaderboard check.
# `python -m auvbench.leaderboard check` re-evaluates every submission in a sandboxed child process
# (2 GiB address space, 600 s) and fails, naming the file and the reason, if any current entry does not
# verify or the generated leaderboard files are not what `build` produces.
name: leaderboard

on:
  pull_request:
  push:
    branches: [main]

permissions:
  contents: read

jobs:
  check:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Headless Chromium for the page test
        run: sudo apt-get update -qq && sudo apt-get install -y -qq chromium chromium-driver
      - name: Install (torch pinned to the CPU wheel first)
        run: pip install --quiet torch==2.13.0 -e ".[all]"
      - name: Lint
        run: ruff check .
      - name: Leaderboard check (validate, sandboxed re-evaluation, generated files)
        run: python -m auvbench.leaderboard check
      - name: Benchmarks, once each without timing
        run: python -m pytest benchmarks --benchmark-disable -q -p no:cacheprovider
      - name: Tests
        run: python -m pytest
