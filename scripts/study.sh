#!/usr/bin/env bash
# The paper's study at its size (docs/reproduction.md), resumable.
#
#     scripts/study.sh [DB]        # default DB: ../runs/study.sqlite
#
# Runs, one after the other, each resuming what DB already holds:
#   fig3, fig2, peers (gaitopt experiment GROUP), then gaitopt reevaluate of fig2 and
#   peers at 200 and 1000 trials (the team's table), then params.
# A fresh DB is first filled from the committed archives (docs/data/study/*.jsonl.xz),
# so a new machine goes on where the last one stopped. Niced, 2 workers; start it
# in the background:  nohup scripts/study.sh > study.log 2>&1 &
# Before stopping a session: gaitopt export --db DB --group G --out docs/data/study/G.jsonl.xz
# for every group that ran, then python docs/make_reproduction.py.
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:-../runs/study.sqlite}
GAITOPT=${GAITOPT:-.venv/bin/gaitopt}
WORKERS=${WORKERS:-2}
run() { echo "[study] $(date -u +%FT%TZ) gaitopt $*"; nice -n 10 "$GAITOPT" "$@"; }
source scripts/study-lib.sh
require_pinned_mujoco
restore_db "$DB"
for group in fig3 fig2 peers; do
    run experiment "$group" --workers "$WORKERS" --db "$DB"
done
# params does not need the re-evaluations: a group whose replay fails (its message is
# in the log) does not keep the machine idle until someone looks.
for group in fig2 peers; do
    run reevaluate --group "$group" --at 200 1000 --workers "$WORKERS" --db "$DB" ||
        echo "[study] $(date -u +%FT%TZ) reevaluate --group $group failed (above); going on"
done
run experiment params --workers "$WORKERS" --db "$DB"
echo "[study] $(date -u +%FT%TZ) done"
