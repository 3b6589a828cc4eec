#!/usr/bin/env bash
# Creates tools/mujoco/.venv (Python 3.11) with the pinned packages of requirements.txt.
# Idempotent: an existing venv whose packages already match is left as it is.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv"
req="$here/requirements.txt"
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"

if [[ -x "$venv/bin/python" && -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
  exit 0
fi

py="${PYTHON:-}"
if [[ -z "$py" ]]; then
  for c in python3.11 python3; do
    if command -v "$c" >/dev/null 2>&1 &&
      "$c" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)' 2>/dev/null; then
      py="$c"
      break
    fi
  done
fi
if [[ -z "$py" ]]; then
  echo "setup.sh: Python 3.11 not found (set PYTHON=/path/to/python3.11)" >&2
  exit 1
fi

if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup.sh: creating $venv with $("$py" --version)" >&2
  "$py" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req"
"$venv/bin/python" -c 'import mujoco, numpy; print("setup.sh: mujoco", mujoco.__version__, "numpy", numpy.__version__)' >&2
echo "$want" >"$stamp"
