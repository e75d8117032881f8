# Sourced by scripts/study.sh and scripts/after-study.sh (run from the repository root,
# with GAITOPT set).

# Stop unless the MuJoCo of constraints.txt is installed: another release computes the
# same trial with other rounding, which a walk amplifies, so a stored run would not
# resume.
require_pinned_mujoco() {
    local want have
    want=$(sed -n 's/^mujoco==//p' constraints.txt)
    have=$("$GAITOPT" --version | sed -n 's/.*(mujoco \([^,)]*\).*/\1/p')
    if [ "$have" != "$want" ]; then
        echo "$(basename "$0"): MuJoCo ${have:-(none)} is installed, the study's runs were" \
            "made with $want (constraints.txt); install it (make test) and run again" >&2
        exit 2
    fi
}

# A database that does not exist yet is filled from the committed archives first
# (docs/data/study/*.jsonl.xz), so a new machine goes on where the last one stopped.
restore_db() {
    local db=$1 archive
    [ -e "$db" ] && return 0
    mkdir -p "$(dirname "$db")"
    for archive in docs/data/study/*.jsonl.xz; do
        if [ -e "$archive" ]; then
            "$GAITOPT" import "$archive" --db "$db" || return 1  # a broken archive stops it
        fi
    done
}
