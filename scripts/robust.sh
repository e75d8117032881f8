#!/usr/bin/env bash
# The group robust (docs/robustness.md), then the stress tests its comparison rests on:
#
#     scripts/robust.sh DB        # resumable: run it again after a stop, on any machine
#
# A DB that does not exist yet is first filled from docs/data/study/*.jsonl.xz (the
# study's race-cma and pgrl2 are the arms with the paper's objective) and from
# docs/data/robust/robust.jsonl.xz (what the group had stored). Then, in turn:
# 1. gaitopt experiment robust (3 x 10 episodes x 1000 trials and their K x R
#    re-evaluations; about 5.5 core-hours by its dry run, 3 h on 2 idle cores);
# 2. gaitopt reevaluate --group robust --at 200 1000 (each recommendation, R = 10);
# 3. gaitopt stress of every episode's recommendation after 1000 and after 200 trials,
#    robust against paper objective, into docs/data/robust/stress-{1000,200}.json; each
#    walk is kept in a journal beside DB (DB.stress-N.jsonl), so a stopped stress test
#    goes on where it stopped.
# Before you stop it (or the machine goes), commit what the group has stored (the runs' archive and the
# stress journals, compressed, in docs/data/robust/):
#     scripts/robust.sh DB --export
# To keep later commits from changing the code of a run under way, start it from a
# pinned checkout, niced:
#     nohup scripts/robust.sh DB > robust.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:?usage: scripts/robust.sh DB [--export]}
GAITOPT=${GAITOPT:-.venv/bin/gaitopt}
WORKERS=${WORKERS:-2}
OUT=docs/data/robust
source scripts/study-lib.sh
require_pinned_mujoco
journal() { echo "$DB.stress-$1.jsonl"; }
if [ "${2:-}" = "--export" ]; then
    "$GAITOPT" export --db "$DB" --group robust --out "$OUT/robust.jsonl.xz"
    for at in 1000 200; do
        if [ -s "$(journal "$at")" ]; then
            xz -9 -c "$(journal "$at")" > "$OUT/stress-$at.walks.jsonl.xz.tmp"
            mv "$OUT/stress-$at.walks.jsonl.xz.tmp" "$OUT/stress-$at.walks.jsonl.xz"
            echo "[robust] $(journal "$at") -> $OUT/stress-$at.walks.jsonl.xz"
        fi
    done
    exit 0
fi
if [ ! -e "$DB" ]; then
    restore_db "$DB"
    if [ -e docs/data/robust/robust.jsonl.xz ]; then
        "$GAITOPT" import docs/data/robust/robust.jsonl.xz --db "$DB"
    fi
fi
run() { echo "[robust] $(date -u +%FT%TZ) gaitopt $*" >&2; nice -n 10 "$GAITOPT" "$@"; }
run experiment robust --workers "$WORKERS" --db "$DB"
run reevaluate --group robust --at 200 1000 --workers "$WORKERS" --db "$DB"
mkdir -p "$OUT"
for at in 1000 200; do
    if [ ! -e "$(journal "$at")" ] && [ -e "$OUT/stress-$at.walks.jsonl.xz" ]; then
        xz -dc "$OUT/stress-$at.walks.jsonl.xz" > "$(journal "$at")"
    fi
    run stress --run race-cma-robust --run race-cma-robust-step --run race-cma \
        --run pgrl2-robust --run pgrl2 \
        --at "$at" --seeds 20 --workers "$WORKERS" --db "$DB" --journal "$(journal "$at")" \
        --out "$OUT/stress-$at.json" --plot "$OUT/stress-$at.png" > "$OUT/stress-$at.txt"
done
echo "[robust] $(date -u +%FT%TZ) done"
