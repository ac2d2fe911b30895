#!/usr/bin/env bash
# Installs the PyBullet bridge's requirements into a virtual environment and prints the
# path of the Python interpreter to use (export it as SPECREPAIR_PYTHON).
#
#   SPECREPAIR_PYTHON="$(adapters/pybullet/setup.sh)" cargo test
#
# Idempotent: when the environment already imports the pinned pybullet it only prints the
# path (well under a second). Progress and pip output go to stderr; stdout carries the path.
#
# Environment:
#   SPECREPAIR_VENV        where to put the virtual environment (default: <repo>/.venv)
#   SPECREPAIR_BASE_PYTHON interpreter that creates it (default: the newest python3.11 ..
#                          python3.9 on PATH, so that pip finds a binary wheel, else python3)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
req="$here/requirements.txt"
venv="${SPECREPAIR_VENV:-$repo/.venv}"
want="$(sed -n 's/^pybullet==\([^[:space:]]*\).*/\1/p' "$req")"

log() { echo "setup.sh: $*" >&2; }

has_pybullet() {
    "$1" - "$want" >/dev/null 2>&1 <<'PY'
import sys
from importlib.metadata import version
import pybullet  # noqa: F401  (also checks that the extension module loads)
sys.exit(0 if version("pybullet") == sys.argv[1] else 1)
PY
}

py="$venv/bin/python"
if [[ -x "$py" ]] && has_pybullet "$py"; then
    echo "$py"
    exit 0
fi

pick_base() {
    if [[ -n "${SPECREPAIR_BASE_PYTHON:-}" ]]; then
        echo "$SPECREPAIR_BASE_PYTHON"
        return
    fi
    # pybullet 3.2.7 publishes wheels up to CPython 3.11 (newer ones compile the sdist);
    # its wheels need NumPy 2, which needs Python >= 3.9.
    for v in 3.11 3.10 3.9; do
        if command -v "python$v" >/dev/null 2>&1 && "python$v" -c 'import venv' >/dev/null 2>&1; then
            echo "python$v"
            return
        fi
    done
    echo python3
}

if [[ ! -x "$py" ]]; then
    base="$(pick_base)"
    command -v "$base" >/dev/null 2>&1 || { log "no Python interpreter '$base' found"; exit 1; }
    log "creating virtual environment $venv with $("$base" -c 'import sys; print(sys.version.split()[0])')"
    if ! "$base" -m venv "$venv" >&2; then
        log "'$base -m venv' failed (on Debian/Ubuntu: apt-get install python3-venv)"
        exit 1
    fi
fi

if "$py" -c 'import sys; sys.exit(sys.version_info < (3, 12))' 2>/dev/null; then
    log "Python $("$py" -c 'import sys; print(sys.version.split()[0])') has no pybullet==$want wheel;" \
        "pip compiles it from source (about 6 minutes on 2 cores; needs g++ and the Python" \
        "headers, e.g. apt-get install g++ python3-dev)"
fi
log "installing $(grep -v '^#' "$req" | xargs) into $venv"
"$py" -m pip install --disable-pip-version-check -q -r "$req" >&2
has_pybullet "$py" || { log "pybullet still not importable from $py"; exit 1; }
echo "$py"
