#!/usr/bin/env bash
# Commit every complete reference run (result.json present) that has uncommitted files: its monitor.csv,
# config.yml, training.json, result.json and agent.zip, and heldout.csv where the run has a held-out curve.
# Checkpoints and partial runs are never added.
# Only these paths are staged and committed (git commit -- <paths>); retries while another commit holds the index.
set -euo pipefail
cd "$(dirname "$0")/../.."
paths=()
runs=0
for result in leaderboard/reference/runs/*/*/seed*/result.json; do
  [ -f "$result" ] || continue
  run=$(dirname "$result")
  for name in monitor.csv config.yml training.json result.json agent.zip; do
    file="$run/$name"
    [ -f "$file" ] || { echo "skip $run: no $name" >&2; continue 2; }
  done
  files=("$run/monitor.csv" "$run/config.yml" "$run/training.json" "$run/result.json" "$run/agent.zip")
  [ -f "$run/heldout.csv" ] && files+=("$run/heldout.csv")
  if [ -n "$(git status --porcelain --ignored -- "${files[@]}")" ]; then
    paths+=("${files[@]}")
    runs=$((runs + 1))
  fi
done
if [ ${#paths[@]} -eq 0 ]; then echo "no new complete run"; exit 0; fi
for attempt in 1 2 3 4 5 6 7 8 9 10; do
  if git add -f -- "${paths[@]}" && git commit -q -m "reference runs: $runs complete run(s) (monitor, config, training record, result, agent)" -- "${paths[@]}"; then
    echo "committed $runs run(s)"; exit 0
  fi
  echo "git busy (attempt $attempt), retrying" >&2; sleep 3
done
exit 1
