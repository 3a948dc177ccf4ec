#!/usr/bin/env bash
# Set up cpgctl on a fresh machine: a virtual environment in .venv with the package (editable) and its
# test dependencies, and the system libraries MuJoCo's headless renderer needs (EGL on Mesa).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1' || ! ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing Mesa EGL (headless rendering for figures)" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null
  else
    echo "setup: warning: libEGL / Mesa not found; rendered figures (Fig. 2c, --video) need them" >&2
  fi
fi

PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
# setuptools' build warnings are noise here; a failed install shows everything pip said.
if ! log=$(.venv/bin/python -m pip install -q -e '.[test]' 2>&1); then
  echo "$log" >&2
  echo "setup: pip install failed" >&2
  exit 1
fi
# MuJoCo Warp (--physics warp, tests/test_warp.py on Warp's CPU device): optional, its tests skip without it
if ! log=$(.venv/bin/python -m pip install -q -e '.[warp]' 2>&1); then
  echo "$log" | tail -3 >&2
  echo "setup: warning: the warp extra (mujoco-warp) did not install; --physics warp and its tests are unavailable" >&2
fi
.venv/bin/python -c "import cpgctl, mujoco; print(f'setup: cpgctl {cpgctl.__version__}, mujoco {mujoco.__version__} in .venv')" >&2
