#!/usr/bin/env bash
# What waits for the study's cores (issue 16): Optuna's GP sampler at 1000 trials on
# the seven synthetic problems other than the cliff, 20 seeds each (docs/optimizers.md,
# "Still to do"): about 140 runs of a minute or more each on an idle core.
#
#     scripts/after-study.sh           # two processes, one per core; resumable
#
# Each process appends every finished run to its file in docs/data/bench/ and skips
# the runs already there, so a stopped bench goes on where it stopped, on any machine
# that has the committed files. Commit them before a session ends. Then:
#     python bench/optimizers_synthetic.py --table docs/data/bench/optuna-gp-1000-*.jsonl
# Start it when the study's params run has finished (one heavy computation at a time):
#     nohup scripts/after-study.sh > after-study.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-.venv/bin/python}
OUT=docs/data/bench
mkdir -p "$OUT"
bench() {
    nice -n 10 "$PYTHON" bench/optimizers_synthetic.py --configs optuna-gp --trials 1000 \
        --out "$OUT/optuna-gp-1000-$1.jsonl" --problems "${@:2}"
}
echo "[after-study] $(date -u +%FT%TZ) Optuna GP at 1000 trials"
bench a plateau sphere sphere-noisy rosenbrock > /dev/null &
bench b rosenbrock-noisy rastrigin rastrigin-noisy > /dev/null &
wait
echo "[after-study] $(date -u +%FT%TZ) done"
