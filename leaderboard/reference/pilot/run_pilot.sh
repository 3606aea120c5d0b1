#!/usr/bin/env bash
# The learnability pilot of RandomStatic-v1: ET-SAC-ERE and its blind twin (observation="blind"), 2 training seeds
# each, 150,000 env steps per run, then scored on the first 100 held-out seeds (leaderboard/reference/pilot/score.sh).
# The first pilot (paper-reward/, seed 0, run before v1 set collision and out-of-bounds penalties of -100) learned to
# crash at the first wall: both twins 0.00.
# Resumable: a finished run is skipped, an interrupted one resumes from its checkpoint. Two workers.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=leaderboard/reference/pilot/runs
run() {  # seed, then "et" or "blind"
    local extra=()
    if [ "$2" = blind ]; then extra=(--tag blind --env-kwarg 'observation="blind"'); fi
    OMP_NUM_THREADS=1 python -m baselines.train --algo et-sac-ere --scenario auvbench/RandomStatic-v1 --seed "$1" \
        --out "$out" --timesteps 150000 --checkpoint-every 50 --no-evaluate "${extra[@]}"
}
(run 0 et && run 1 et) > "$out.et.log" 2>&1 &
(run 0 blind && run 1 blind) > "$out.blind.log" 2>&1 &
wait
