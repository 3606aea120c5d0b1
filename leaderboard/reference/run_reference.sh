#!/usr/bin/env bash
# Train the reference runs (178: 78 of 500 episodes each, then 100 of 150,000 env steps on the main track) into
# leaderboard/reference/runs/.
# Resumable: complete runs (result.json present) are skipped, interrupted ones resume from their checkpoint.
# Priority order (baselines/reference_plan.py): paper protocol seed 0 of all 12 method x scenario pairs, then
# seed 1, then seed 2; then the ET-SAC-ERE ablation (reward=plain, observation=oracle) on the paper scenarios;
# then the four methods on RandomStatic-v0 and RandomDynamic-v0 (500 episodes, evaluated on 100 test seeds); then
# the main track: the four methods and ET-SAC-ERE's blind twin on RandomStatic-v3 and RandomDynamic-v3, seeds 0-9,
# 150,000 env steps each, with held-out curves (about 24 CPU hours).
# All runs share one pool of 2 single-thread workers, so no core idles between stages. The same runs, stage by
# stage, with the sweep CLI: `python -m baselines.reference_plan commands`.
#
#   setsid nohup bash leaderboard/reference/run_reference.sh > leaderboard/reference/sweep.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/../.."
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONUNBUFFERED=1
echo "start $(date -u +%FT%TZ) commit $(git rev-parse --short HEAD)"
python -m baselines.reference_plan run --out leaderboard/reference/runs --workers "${WORKERS:-2}"
echo "end $(date -u +%FT%TZ)"
