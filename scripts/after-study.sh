#!/usr/bin/env bash
# What waits for the study's cores (docs/optimizers.md), in turn:
# 1. The group confirm (race-cma against the best paper method on episodes of its own,
#    docs/optimizers.md "Is race-cma's lead real?") in the study's database, then the
#    re-evaluation of every recommendation: 9 to 12 core-hours by its dry runs. First,
#    because it answers on the gait whether race-cma's lead is real.
# 2. Optuna's GP sampler at 1000 trials on the seven synthetic problems other than the
#    cliff, 20 seeds each: about 140 runs of one to four minutes each; two processes,
#    one per core, each taking every other run (--shard) and appending every finished
#    one to its file in docs/data/bench/, skipping the runs already in either file.
#
#     scripts/after-study.sh [DB]      # default DB: ../runs/study.sqlite; resumable
#
# Both resume where they stopped, on any machine that has the committed files (a fresh
# DB is first filled from docs/data/study/*.jsonl.xz, as scripts/study.sh does). Before
# a session ends, commit
#     gaitopt export --db DB --group confirm --out docs/data/study/confirm.jsonl.xz
# and docs/data/bench/optuna-gp-1000-*.jsonl, then python docs/make_reproduction.py;
# once the bench is done, python bench/optimizers_synthetic.py --table
# docs/data/bench/optuna-gp-1000-*.jsonl. To keep later commits from changing the code
# of a run under way, start it from a pinned checkout (docs/reproduction.md, "Where the
# runs stand"), one heavy computation at a time:
#     nohup scripts/after-study.sh > after-study.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:-../runs/study.sqlite}
PYTHON=${PYTHON:-.venv/bin/python}
GAITOPT=${GAITOPT:-.venv/bin/gaitopt}
WORKERS=${WORKERS:-2}
OUT=docs/data/bench
source scripts/study-lib.sh
require_pinned_mujoco
restore_db "$DB"
run() { echo "[after-study] $(date -u +%FT%TZ) gaitopt $*"; nice -n 10 "$GAITOPT" "$@"; }
run experiment confirm --workers "$WORKERS" --db "$DB"
run reevaluate --group confirm --workers "$WORKERS" --db "$DB"
mkdir -p "$OUT"
PROBLEMS=(plateau sphere sphere-noisy rosenbrock rosenbrock-noisy rastrigin rastrigin-noisy)
bench() {  # bench SHARD FILE OTHER_FILE: every other run, into FILE
    nice -n 10 "$PYTHON" bench/optimizers_synthetic.py --configs optuna-gp --trials 1000 \
        --problems "${PROBLEMS[@]}" --shard "$1/2" --out "$OUT/optuna-gp-1000-$2.jsonl" \
        --skip "$OUT/optuna-gp-1000-$3.jsonl"
}
echo "[after-study] $(date -u +%FT%TZ) Optuna GP at 1000 trials"
bench 0 a b > /dev/null &
bench 1 b a > /dev/null &
wait
echo "[after-study] $(date -u +%FT%TZ) done"
