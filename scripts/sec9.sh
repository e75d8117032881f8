#!/usr/bin/env bash
# The paper's Sec. IX on the stand-in robot (docs/reproduction.md, "Sec. IX"): robot
# runs that gaitopt treats exactly as runs on a real robot (`gaitopt robot start`, then
# `gaitopt robot run --driver standin`), one after the other, in this order:
#
#   run                          configuration                        trials  repeats
#   sec9-race-cma-200-S          real-race-cma (hand-tuned start)        200  S = 1..3
#   sec9-pgrl2-S                 real (PGRL 2, hand-tuned start)        1000  S = 1
#   sec9-model-race-cma-200-S    scripts/sec9/real-race-cma-from-model   200  S = 1..3
#   sec9-robust-race-cma-200-S   scripts/sec9/real-race-cma-from-robust  200  S = 1..3
#   sec9-race-cma-1000-S         real-race-cma                          1000  S = 1
#   sec9-model-pgrl2-S           scripts/sec9/real-from-model           1000  S = 1
#   sec9-model-race-cma-1000-S   scripts/sec9/real-race-cma-from-model  1000  S = 1
#   ... then S = 2 and 3 of the 1000-trial runs; then, from the robust gait,
#   sec9-robust-pgrl2-S          scripts/sec9/real-from-robust          1000  S = 1..3
#   sec9-robust-race-cma-1000-S  scripts/sec9/real-race-cma-from-robust 1000  S = 1..3
#   sec9-race-cma2-200-S         scripts/sec9/real-race-cma2 (race-cma2)  200  S = 1..3
#   sec9-race-cma-200-S, sec9-race-cma2-200-S, in turn                    200  S = 4..10
#     (docs/make_sec9.py tests race-cma2's gains against race-cma's over the 10 of each)
#   sec9-pgrl2-S                 real (PGRL 2, hand-tuned start)        1000  S = 4..10
#     (docs/make_sec9.py tests race-cma's 200-trial gains against these 10)
#
#     scripts/sec9.sh DB            # resumable: run it again after a stop, on any machine
#     scripts/sec9.sh DB --export   # write each run's archive now (do it before a stop)
#
# The robust runs start from the group robust's race-cma gait (docs/robustness.md),
# chosen by the rule of the model's gait, fixed before either group's first trial: the
# race-cma-robust recommendation after 1000 trials of the episode whose re-evaluation
# had the highest mean. Their configurations (real-race-cma-from-robust,
# real-from-robust) are written by scripts/sec9_start.py from
# docs/data/robust/robust.jsonl.xz when that archive holds every episode's
# re-evaluations, on the templates of the runs from the model's gait; until then they
# are skipped (commit the files once written).
#
# A DB that does not exist yet is first filled from docs/data/sec9/*.jsonl.xz. Every
# run's archive is written to docs/data/sec9/RUN.jsonl.xz when it finishes; commit them.
# `python docs/make_sec9.py` then re-walks the start and end gaits and rebuilds the
# table and the plot. To keep later commits from changing the code of a run under way,
# start it from a pinned checkout, niced:  nohup scripts/sec9.sh DB > sec9.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:?usage: scripts/sec9.sh DB [--export]}
GAITOPT=${GAITOPT:-.venv/bin/gaitopt}
PYTHON=${PYTHON:-$(dirname "$GAITOPT")/python}
OUT=docs/data/sec9
ROBUST_START=scripts/sec9/real-race-cma-from-robust.toml
ROBUST_PGRL=scripts/sec9/real-from-robust.toml
source scripts/study-lib.sh
require_pinned_mujoco
mkdir -p "$OUT" "$(dirname "$DB")"
if [ ! -e "$DB" ]; then
    for archive in "$OUT"/*.jsonl.xz; do
        [ -e "$archive" ] && "$GAITOPT" import "$archive" --db "$DB"
    done
fi

PLAN=()
for s in 1 2 3; do PLAN+=("sec9-race-cma-200-$s real-race-cma 200 $s"); done
PLAN+=("sec9-pgrl2-1 real 1000 1")
for s in 1 2 3; do
    PLAN+=("sec9-model-race-cma-200-$s scripts/sec9/real-race-cma-from-model.toml 200 $s")
done
for s in 1 2 3; do PLAN+=("sec9-robust-race-cma-200-$s $ROBUST_START 200 $s"); done
for s in 1 2 3; do
    [ "$s" = 1 ] || PLAN+=("sec9-pgrl2-$s real 1000 $s")
    PLAN+=("sec9-race-cma-1000-$s real-race-cma 1000 $s")
    PLAN+=("sec9-model-pgrl2-$s scripts/sec9/real-from-model.toml 1000 $s")
    PLAN+=("sec9-model-race-cma-1000-$s scripts/sec9/real-race-cma-from-model.toml 1000 $s")
done
for s in 1 2 3; do
    PLAN+=("sec9-robust-pgrl2-$s $ROBUST_PGRL 1000 $s")
    PLAN+=("sec9-robust-race-cma-1000-$s $ROBUST_START 1000 $s")
done
for s in 1 2 3; do PLAN+=("sec9-race-cma2-200-$s scripts/sec9/real-race-cma2.toml 200 $s"); done
for s in 4 5 6 7 8 9 10; do  # repeats for the page's test of race-cma2 against race-cma
    PLAN+=("sec9-race-cma-200-$s real-race-cma 200 $s")
    PLAN+=("sec9-race-cma2-200-$s scripts/sec9/real-race-cma2.toml 200 $s")
done
for s in 4 5 6 7 8 9 10; do  # repeats for the page's test of race-cma against PGRL 2
    PLAN+=("sec9-pgrl2-$s real 1000 $s")
done

export_run() { "$GAITOPT" export --db "$DB" --run "$1" --out "$OUT/$1.jsonl.xz" > /dev/null; }

if [ "${2:-}" = "--export" ]; then
    for entry in "${PLAN[@]}"; do
        read -r name _ <<< "$entry"
        if "$GAITOPT" robot status "$name" --db "$DB" > /dev/null 2>&1; then
            export_run "$name" && echo "[sec9] $name -> $OUT/$name.jsonl.xz"
        fi
    done
    exit 0
fi

robust_start() {  # robust_start CONFIG: write scripts/sec9/NAME-from-robust.toml if missing
    local config=$1 name
    [ -e "$config" ] && return 0
    name=$(basename "$config" .toml)
    "$PYTHON" scripts/sec9_start.py docs/data/robust/robust.jsonl.xz race-cma-robust \
        --like "scripts/sec9/${name%-from-robust}-from-model.toml" --name "$name" \
        > "$config.tmp" 2> /dev/null && mv "$config.tmp" "$config" && return 0
    rm -f "$config.tmp"
    return 1
}

for entry in "${PLAN[@]}"; do
    read -r name config trials seed <<< "$entry"
    if [[ "$config" == *-from-robust.toml ]] && ! robust_start "$config"; then
        echo "[sec9] $name: the group robust has no re-evaluated race-cma-robust gait yet; skipped"
        continue
    fi
    echo "[sec9] $(date -u +%FT%TZ) $name: $config, $trials trials, seed $seed"
    nice -n 10 "$GAITOPT" robot start "$name" --config "$config" --trials "$trials" \
        --seed "$seed" --db "$DB" > /dev/null
    nice -n 10 "$GAITOPT" robot run "$name" --driver standin --db "$DB"
    export_run "$name"
done
echo "[sec9] $(date -u +%FT%TZ) done"
