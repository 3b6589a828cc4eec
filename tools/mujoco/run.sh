#!/usr/bin/env bash
# tools/mujoco/run.sh ROBOT.urdf [--spec S] [--design DIR] [--pins] [--short] [--json] [...]
# The generated controller crate, unmodified, on MuJoCo (bolted feet and on a floor), with
# hinfgen's push and mass figures side by side. Makes the venv (setup.sh) when missing.
# Runs at nice 10 (the simulations are CPU-heavy). See tools/mujoco/README.md.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
"$here/setup.sh"
export PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}"
export PYTHONDONTWRITEBYTECODE=1
# MuJoCo is single-threaded per model here; keep numpy's BLAS from oversubscribing.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec nice -n 10 "$here/.venv/bin/python" -m hmj "$@"
