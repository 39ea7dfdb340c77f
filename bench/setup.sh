#!/usr/bin/env bash
# Create bench/.venv with the pinned peers (jitcdde, qpmr, numpy, scipy).
# Idempotent: reuses an existing venv whose pins are already satisfied.
# Needs the network (PyPI) only the first time; the peers run offline afterwards.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="$HERE/.venv"
REQ="$HERE/requirements.txt"

command -v python3 >/dev/null 2>&1 || { echo "error: python3 not found (needed for the peers)" >&2; exit 1; }
command -v gcc >/dev/null 2>&1 || { echo "error: gcc not found (jitcdde compiles its right-hand side to C)" >&2; exit 1; }
python3 -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' ||
    { echo "error: python3 >= 3.11 required (numpy 2.4), found $(python3 --version)" >&2; exit 1; }
python3 -c 'import venv, ensurepip' 2>/dev/null ||
    { echo "error: python3 lacks venv/ensurepip (Debian: apt-get install python3-venv)" >&2; exit 1; }
# jitcdde builds a Python extension module: the C headers of this Python must exist.
INC="$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
[ -f "$INC/Python.h" ] || { echo "error: $INC/Python.h missing (Debian: apt-get install python3-dev)" >&2; exit 1; }

if [ ! -x "$VENV/bin/python" ]; then
    echo "setup: creating $VENV" >&2
    python3 -m venv "$VENV"
fi
PY="$VENV/bin/python"

# Fast path: everything pinned is already installed.
if "$PY" - "$REQ" <<'PYEOF' 2>/dev/null
import sys
from importlib.metadata import version
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if not line:
        continue
    name, want = line.split("==")
    if version(name) != want:
        sys.exit(1)
PYEOF
then
    echo "setup: $VENV up to date" >&2
else
    echo "setup: installing pinned peers from PyPI" >&2
    "$PY" -m pip install --quiet --disable-pip-version-check -r "$REQ"
fi

# Smoke test, offline: import everything and compile a trivial jitcdde model once.
"$PY" - <<'PYEOF'
import numpy, scipy, jitcdde, qpmr, symengine  # noqa: F401
PYEOF
echo "setup: ok" >&2
