#!/usr/bin/env bash
# Commit every complete reference run (result.json present) that has uncommitted files: its monitor.csv,
# config.yml, training.json, result.json and agent.zip. Checkpoints and partial runs are never added.
# Only these paths are staged and committed (git commit -- <paths>); retries while another commit holds the index.
set -euo pipefail
cd "$(dirname "$0")/../.."
paths=()
for result in leaderboard/reference/runs/*/*/seed*/result.json; do
  [ -f "$result" ] || continue
  run=$(dirname "$result")
  for name in monitor.csv config.yml training.json result.json agent.zip; do
    file="$run/$name"
    [ -f "$file" ] || { echo "skip $run: no $name" >&2; continue 2; }
  done
  if [ -n "$(git status --porcelain --ignored -- "$run/monitor.csv" "$run/config.yml" "$run/training.json" "$run/result.json" "$run/agent.zip")" ]; then
    paths+=("$run/monitor.csv" "$run/config.yml" "$run/training.json" "$run/result.json" "$run/agent.zip")
  fi
done
if [ ${#paths[@]} -eq 0 ]; then echo "no new complete run"; exit 0; fi
runs=$(( ${#paths[@]} / 5 ))
for attempt in 1 2 3 4 5 6 7 8 9 10; do
  if git add -f -- "${paths[@]}" && git commit -q -m "reference runs: $runs complete run(s) (monitor, config, training record, result, agent)" -- "${paths[@]}"; then
    echo "committed $runs run(s)"; exit 0
  fi
  echo "git busy (attempt $attempt), retrying" >&2; sleep 3
done
exit 1
