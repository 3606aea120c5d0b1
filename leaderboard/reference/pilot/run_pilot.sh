#!/usr/bin/env bash
# The learnability pilots: ET-SAC-ERE and its blind twin (observation="blind"), 2 training seeds each,
# 150,000 env steps per run, then scored on the first 100 held-out seeds (leaderboard/reference/pilot/score.sh).
#   runs/  RandomStatic-v1 (the first pilot, which led to v2; paper-reward/ holds an earlier seed-0 pair trained
#          before v1 set collision and out-of-bounds penalties of -100: both twins learned to crash at wall 1);
#   v2/    RandomStatic-v2, with the held-out curve (100 test seeds every 10,000 env steps, heldout.csv);
#   v3/    RandomStatic-v3 (room between walls and the progress term), with the held-out curve.
#   v3-300k/  RandomStatic-v3 at twice the budget (300,000 env steps), with the held-out curve: the main track's
#          curves were still rising at 150,000 steps (docs/main_track.md). Both sighted seeds train first.
# Resumable: a finished run is skipped, an interrupted one resumes from its checkpoint. The v1 pilot runs four
# workers at a time (two sighted, two blind), the v2 and v3 pilots two (one seed's pair; v2's first ran four).
#   bash leaderboard/reference/pilot/run_pilot.sh          # every pilot
#   bash leaderboard/reference/pilot/run_pilot.sh v3       # one of runs, v2, v3, v3-300k
set -euo pipefail
cd "$(dirname "$0")/../../.."
pilot=leaderboard/reference/pilot
run() {  # scenario, out, seed, "et" or "blind", env steps, extra options...
    local scenario=$1 out=$2 seed=$3 kind=$4 timesteps=$5
    shift 5
    local extra=("$@")
    if [ "$kind" = blind ]; then extra+=(--tag blind --env-kwarg 'observation="blind"'); fi
    OMP_NUM_THREADS=1 python -m baselines.train --algo et-sac-ere --scenario "auvbench/$scenario" --seed "$seed" \
        --out "$out" --timesteps "$timesteps" --checkpoint-every 50 --no-evaluate "${extra[@]}"
}
wanted=${1:-all}
want() { [ "$wanted" = all ] || [ "$wanted" = "$1" ]; }
want runs && for seed in 0 1; do
    for kind in et blind; do
        run RandomStatic-v1 "$pilot/runs" "$seed" "$kind" 150000 > "$pilot/runs.$kind$seed.log" 2>&1 &
    done
done
wait
with_curve() {  # version, env steps, folder, order: the pilot on RandomStatic-v<version> into $pilot/<folder>/,
    # two runs at a time: one seed's pair (order "pairs"), or both sighted seeds and then both blind ones ("kinds")
    local pairs=("0 et" "0 blind" "1 et" "1 blind")
    [ "$4" = kinds ] && pairs=("0 et" "1 et" "0 blind" "1 blind")
    for i in 0 2; do
        for job in "${pairs[@]:$i:2}"; do
            read -r seed kind <<< "$job"
            run "RandomStatic-v$1" "$pilot/$3" "$seed" "$kind" "$2" --heldout-every 10000 \
                > "$pilot/$3.$kind$seed.log" 2>&1 &
        done
        wait
    done
}
if want v2; then with_curve 2 150000 v2 pairs; fi
if want v3; then with_curve 3 150000 v3 pairs; fi
if want v3-300k; then with_curve 3 300000 v3-300k kinds; fi
