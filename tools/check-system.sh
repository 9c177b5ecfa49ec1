#!/bin/sh
# Checks what `make` needs from the system and says how to install whatever is
# missing (Debian/Ubuntu package names).
#   tools/check-system.sh PYTHON          Python 3.11+ with venv (fails without)
#   tools/check-system.sh PYTHON --gl     also the EGL/Mesa libraries of the gl engine
#   tools/check-system.sh PYTHON --gl --window   and Xvfb, xdotool, Chromium and npm, for the window and browser tests
python="${1:-python3.11}"
missing=0
if ! command -v "$python" >/dev/null 2>&1; then
    echo "error: $python is not installed.  Install it with: sudo apt-get install python3.11 python3.11-venv" >&2
    missing=1
elif ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "error: $python is older than 3.11." >&2
    missing=1
elif ! "$python" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    echo "error: $python cannot create virtual environments.  Install: sudo apt-get install python3.11-venv" >&2
    missing=1
fi
if [ "${2:-}" = "--gl" ]; then
    libs=$( (ldconfig -p 2>/dev/null || /sbin/ldconfig -p 2>/dev/null) | tr -s ' ')
    need=""
    echo "$libs" | grep -q 'libEGL.so.1 ' || need="$need libegl1"
    echo "$libs" | grep -q 'libEGL_mesa.so.0 ' || need="$need libegl-mesa0"
    found_dri=""
    for driver in /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so; do
        [ -e "$driver" ] && found_dri=yes
    done
    [ -n "$found_dri" ] || need="$need libgl1-mesa-dri"
    if [ -n "$need" ]; then
        echo "error: the gl engine (and its tests) need the EGL and Mesa libraries:$need" >&2
        echo "       install them with: sudo apt-get install$need" >&2
        missing=1
    fi
fi
if [ "${3:-}" = "--window" ]; then
    need=""
    command -v Xvfb >/dev/null 2>&1 || need="$need xvfb"
    command -v xdotool >/dev/null 2>&1 || need="$need xdotool"
    command -v chromium >/dev/null 2>&1 || need="$need chromium"
    command -v npm >/dev/null 2>&1 || need="$need nodejs npm"  # the workbook's editor is bundled with npm
    if [ -n "$need" ]; then
        echo "error: the preview's window tests and the workbook's browser test need:$need" >&2
        echo "       install them with: sudo apt-get install$need" >&2
        missing=1
    fi
fi
exit $missing
