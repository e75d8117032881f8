#!/usr/bin/env bash
# The group fair (docs/reproduction.md, "Equal footing at 200 trials"): every paper
# method from the hand-tuned gait against race-cma, 7 x 10 episodes x 200 trials and
# their K x R re-evaluations, then each recommendation re-evaluated R = 10 times, and
# each method's own output and the common rule's gait as often:
#
#     scripts/fair.sh DB            # resumable: run it again after a stop, on any machine
#     scripts/fair.sh DB --export   # write what the group has stored (do it before a stop)
#
# A DB that does not exist yet is first filled from docs/data/fair/fair.jsonl.xz (what
# the group had stored when it was last exported). When the group has finished,
# `--export` writes docs/data/study/fair.jsonl.xz (beside the study's archives, which
# `python docs/make_reproduction.py` reads) and removes the partial archive; until then
# it writes docs/data/fair/fair.jsonl.xz. To keep later commits from changing the code
# of a run under way, start it from a pinned checkout, niced:
#     nohup scripts/fair.sh DB > fair.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:?usage: scripts/fair.sh DB [--export]}
GAITOPT=${GAITOPT:-.venv/bin/gaitopt}
WORKERS=${WORKERS:-2}
PARTIAL=docs/data/fair/fair.jsonl.xz
DONE=docs/data/study/fair.jsonl.xz
source scripts/study-lib.sh
require_pinned_mujoco
finished() {  # every search trial, its K x R and every recommendation's R walks stored
    "$GAITOPT" experiment fair --dry-run --db "$DB" 2>/dev/null | grep -q "^left: 0 trials" &&
        "$GAITOPT" reevaluate --group fair --dry-run --db "$DB" 2>/dev/null |
        grep -q "^would run 0 trials" &&
        "$GAITOPT" reevaluate --group fair --kind own common --dry-run --db "$DB" 2>/dev/null |
        grep -q "^would run 0 trials"
}
export_group() {
    if finished; then
        "$GAITOPT" export --db "$DB" --group fair --out "$DONE"
        rm -f "$PARTIAL"
    else
        mkdir -p "$(dirname "$PARTIAL")"
        "$GAITOPT" export --db "$DB" --group fair --out "$PARTIAL"
    fi
}
if [ "${2:-}" = "--export" ]; then
    export_group
    exit 0
fi
if [ ! -e "$DB" ]; then
    mkdir -p "$(dirname "$DB")"
    for archive in "$DONE" "$PARTIAL"; do
        [ -e "$archive" ] && "$GAITOPT" import "$archive" --db "$DB"
    done
fi
run() { echo "[fair] $(date -u +%FT%TZ) gaitopt $*"; nice -n 10 "$GAITOPT" "$@"; }
run experiment fair --workers "$WORKERS" --db "$DB"
run reevaluate --group fair --workers "$WORKERS" --db "$DB"
run reevaluate --group fair --kind own common --workers "$WORKERS" --db "$DB"
export_group
echo "[fair] $(date -u +%FT%TZ) done"
