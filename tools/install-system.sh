#!/bin/sh
# Installs the system packages the tests need, where this user can (root, or sudo
# without a password); elsewhere prints the one apt-get line to run, and fails.
# Shared by `make test` and `.ci/run`, so the README's test command does the same
# set-up as CI.
#   tools/install-system.sh PYTHON           everything the tests need
#   tools/install-system.sh PYTHON --base    Python 3.11 with venv only (make demo)
set -eu
cd "$(dirname "$0")/.."
python="${1:-python3.11}"
PACKAGES="libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libglx-mesa0 xvfb xdotool chromium"
command -v npm >/dev/null 2>&1 || PACKAGES="$PACKAGES nodejs npm"  # npm bundles the workbook's editor
CHECK="--gl --window"
if [ "${2:-}" = "--base" ]; then
    PACKAGES=""
    CHECK=""
fi
# shellcheck disable=SC2086
if tools/check-system.sh "$python" $CHECK 2>/dev/null; then
    exit 0
fi
if ! command -v "$python" >/dev/null 2>&1 || ! "$python" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    PACKAGES="python3.11 python3.11-venv $PACKAGES"
fi
if [ "$(id -u)" = 0 ]; then
    as_root=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    as_root="sudo"
else
    tools/check-system.sh "$python" $CHECK || true
    echo "error: cannot install them as $(id -un) (no root, no password-less sudo); run:" >&2
    echo "       sudo apt-get install $PACKAGES" >&2
    exit 1
fi
echo "installing the system packages the tests need: $PACKAGES" >&2
$as_root apt-get update -qq
DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -qq $PACKAGES >/dev/null
tools/check-system.sh "$python" $CHECK
