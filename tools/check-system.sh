#!/bin/sh
# Checks what `make` needs from the system before creating .venv, and says how
# to install whatever is missing (Debian/Ubuntu package names).
python="${1:-python3.11}"
missing=0
if ! command -v "$python" >/dev/null 2>&1; then
    echo "error: $python is not installed.  Install it with: sudo apt-get install python3.11" >&2
    missing=1
elif ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "error: $python is older than 3.11." >&2
    missing=1
elif ! "$python" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    echo "error: $python cannot create virtual environments.  Install: sudo apt-get install python3.11-venv" >&2
    missing=1
fi
exit $missing
