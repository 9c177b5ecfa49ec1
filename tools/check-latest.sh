#!/bin/sh
# The drift check: the suite on the newest releases that pyproject.toml allows, apart from
# the locked environments.  It never blocks a submission; run it by hand or on a schedule,
# and note its result in docs/RELIABILITY.md ("The drift check") with the date.
#
#   tools/check-latest.sh            scratch venvs with the newest releases, what moved
#                                    against constraints/, then `make test` there
#   tools/check-latest.sh --update   the same, and when the suite passes, the new versions
#                                    are written into constraints/ (review, then commit)
#
# It runs `make test` with the venv paths pointed at a scratch folder and the locks at
# /dev/null (nothing pinned), so the set-up is the Makefile's own.  The scratch folder is
# $RAYMARCH_LATEST_DIR, or a new temporary one; it is left for a look afterwards.
set -u
cd "$(dirname "$0")/.."
update=no
[ "${1:-}" = "--update" ] && update=yes
python="${PYTHON:-python3.11}"
scratch="${RAYMARCH_LATEST_DIR:-$(mktemp -d /tmp/raymarch-latest.XXXXXX)}"
mkdir -p "$scratch"
log="$scratch/make-test.log"
echo "drift check, $(date -u +%Y-%m-%d): newest releases in $scratch"
# The extension build (tests/test_mesh.py) finds Blender's tool in the scratch Blender venv.
export RAYMARCH_BLENDER_VENV="$scratch/venv-blender"
# -i: the Blender suite runs even when the main one fails; a failed step shows as "(ignored)".
RAYMARCH_DRIFT_CHECK=1 make -i --no-print-directory PYTHON="$python" VENV="$scratch/venv" \
    BLENDER_VENV="$scratch/venv-blender" LOCK=/dev/null BLENDER_LOCK=/dev/null test >"$log" 2>&1
status=0
grep -q '(ignored)' "$log" && status=1
echo
"$python" tools/lock.py diff "$scratch/venv" constraints/main.txt
"$python" tools/lock.py diff "$scratch/venv-blender" constraints/blender.txt
echo
grep -E '^(FAILED|ERROR) |^=+ .*(passed|failed|error).* =+$|\(ignored\)' "$log" || true
if [ "$status" = 0 ]; then
    echo "the suite passes on the newest releases"
    if [ "$update" = yes ]; then
        "$python" tools/lock.py write "$scratch/venv" constraints/main.txt
        "$python" tools/lock.py write "$scratch/venv-blender" constraints/blender.txt
    fi
else
    echo "the suite FAILS on the newest releases: the locks stay as they are; the log is $log"
fi
exit 0
