#!/usr/bin/env bash
# The PPO probe of RandomStatic-v2: ET-PPO (its hyperparameters per sample) on 16 envs of the native batched env,
# 1,000,000 env steps, sighted and blind (observation="blind"), seed 0, held-out curve every 100,000 env steps on
# the first 100 test seeds. Asks whether v2 is learnable by a baseline at budgets the SAC methods cannot afford
# here (about 150 steps/s). Resumable.
set -euo pipefail
cd "$(dirname "$0")/../../.."
probe=leaderboard/reference/pilot/ppo-probe
run() {
    local extra=()
    if [ "$1" = blind ]; then extra=(--tag blind --env-kwarg 'observation="blind"'); fi
    OMP_NUM_THREADS=1 python -m baselines.train --algo et-ppo --scenario auvbench/RandomStatic-v2 --seed 0 \
        --out "$probe" --config-dir "$probe/configs" --timesteps 1000000 --checkpoint-every 1000 --no-evaluate \
        --heldout-every 100000 "${extra[@]}"
}
run et > "$probe/et.log" 2>&1 &
run blind > "$probe/blind.log" 2>&1 &
wait
