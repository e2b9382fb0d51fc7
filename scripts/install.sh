#!/usr/bin/env bash
# Installs what pysph_f needs, once: system packages (gfortran, HDF5, pkg-config,
# Python headers and venv) through apt-get when root, else the exact command to
# run; then a virtual environment .venv with the package built by pip (meson-python).
# Re-runs are cheap: the package is rebuilt only when its sources changed.
# Sourced by quickstart.sh and test.sh; sets PY to the environment's python.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${PYSPH_F_VENV:-$ROOT/.venv}"

missing=()
command -v gfortran >/dev/null 2>&1 || missing+=(gfortran)
command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
{ pkg-config --exists hdf5 2>/dev/null && ls /usr/include/hdf5/serial/hdf5.mod >/dev/null 2>&1; } \
  || command -v h5fc >/dev/null 2>&1 || missing+=(libhdf5-dev)
PYTHON="${PYTHON:-python3}"
command -v "$PYTHON" >/dev/null 2>&1 || missing+=(python3)
if command -v "$PYTHON" >/dev/null 2>&1; then
  inc=$("$PYTHON" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
  [ -f "$inc/Python.h" ] || missing+=(python3-dev)
  "$PYTHON" -c 'import ensurepip, venv' >/dev/null 2>&1 || missing+=(python3-venv)
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "pysph_f: installing ${missing[*]} with apt-get" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  elif command -v apt-get >/dev/null 2>&1 && sudo -n true >/dev/null 2>&1; then
    echo "pysph_f: installing ${missing[*]} with sudo apt-get" >&2
    sudo -n apt-get update -qq
    sudo -n env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "pysph_f: missing system packages: ${missing[*]}" >&2
    echo "pysph_f: run:  sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
fi

if [ ! -x "$VENV/bin/python" ]; then
  echo "pysph_f: creating the virtual environment $VENV" >&2
  "$PYTHON" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2
fi
PY="$VENV/bin/python"

# rebuild only when the sources changed
stamp="$VENV/.pysph_f-sources"
sum=$(cd "$ROOT" && cat meson.build meson.options pyproject.toml fortran/*.f90 fortran/wrap/*.f90 pysph_f/*.py \
      | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$sum" ] \
   || ! (cd / && "$PY" -c 'import pysph_f._core') >/dev/null 2>&1; then
  echo "pysph_f: building and installing the package (pip install .[test])" >&2
  start=$(date +%s)
  (cd "$ROOT" && "$PY" -m pip install -q ".[test]" >&2)
  echo "$sum" > "$stamp"
  echo "pysph_f: installed in $(( $(date +%s) - start )) s" >&2
fi
export PY VENV ROOT
