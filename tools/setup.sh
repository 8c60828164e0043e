#!/usr/bin/env bash
# Sets snhc up on a fresh Debian/Ubuntu machine, then runs one job.
#   bash tools/setup.sh run    # install everything, then play the built-in demo
#   bash tools/setup.sh live   # install with the tracker, then your head drives the avatar
#   bash tools/setup.sh test   # install everything, then run the test suite
# System packages (Mesa EGL for headless GL, Xvfb for window tests) come from apt; the
# Python side goes into .venv in the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
job="${1:-run}"

python="${PYTHON:-python3}"
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
  echo "setup: snhc needs Python 3.11 or newer as $python (set PYTHON=/path/to/python3.11)" >&2
  exit 1
fi

sudo_cmd=""; [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
need_apt=()
"$python" -c 'import ensurepip, venv' 2>/dev/null || need_apt+=(python3-venv)
# libopenal1: pyglet's audio output for `play --audio` (without it the soundtrack plays silent);
# g++: meshoptimizer (levels of detail) comes from PyPI as source and is compiled at install
for pkg in libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglx-mesa0 libopenal1 \
           xvfb xauth xdotool g++; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
# OSMesa is only the headless fallback, and newer Mesa releases dropped it: take it if offered.
want_osmesa=0
dpkg -s libosmesa6 >/dev/null 2>&1 || want_osmesa=1
if [ ${#need_apt[@]} -gt 0 ] || [ "$want_osmesa" -eq 1 ]; then
  $sudo_cmd apt-get update -qq
  if [ "$want_osmesa" -eq 1 ] && apt-cache show libosmesa6 >/dev/null 2>&1; then
    need_apt+=(libosmesa6)
  fi
  if [ ${#need_apt[@]} -gt 0 ]; then
    echo "setup: installing system packages: ${need_apt[*]}"
    DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${need_apt[@]}" >/dev/null
  fi
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$python" -m venv .venv
fi
# Left in the checkout by earlier layouts: typecheck.sh's link tree, in-tree wheel builds and
# the egg-info at the top (which `python` run from here would take for snhc's metadata).
rm -rf build/typecheck build/mypy-cache build/lib build/bdist.* snhc.egg-info
rmdir build 2>/dev/null || true
# `run` needs only the player; `live` adds the tracker (torch, OpenCV, dlib); `test` the
# tracker and the test tools.
extras=""; [ "$job" = live ] && extras="[tracker]"; [ "$job" = test ] && extras="[tracker,dev]"
stamp=".venv/.snhc-installed-${job}"
# The editable install is the path entry src/ (pyproject.toml): snhc must import from there,
# from any folder; an install of another layout or another checkout is redone.
here="$PWD"
imported=$(cd / && "$here/.venv/bin/python" -c 'import snhc; print(snhc.__file__)' 2>/dev/null \
           || true)
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ] || [ constraints.txt -nt "$stamp" ] \
   || [ "$imported" != "$here/src/snhc/__init__.py" ]; then
  echo "setup: installing snhc${extras} with the versions in constraints.txt into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -c constraints.txt -e ".${extras}"
  touch "$stamp"
fi

export OMP_NUM_THREADS=1
case "$job" in
  run)
    shift || true
    exec .venv/bin/snhc demo "$@" ;;
  live)
    shift || true
    # camera 0; more arguments go to `snhc track` (--device /dev/video2, --body-clip walk.bvh,
    # --vmc HOST:PORT), and a first one that is not an option is the input instead of the
    # camera (a video standing in for it). No camera or no display: one line says so and what
    # to do instead.
    if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
      exec .venv/bin/snhc track "$@" --play
    fi
    exec .venv/bin/snhc track --device 0 --play "$@" ;;
  test)
    shift || true
    # npm tools, exact versions, into .node/ (both run offline once there): the Khronos
    # glTF-Validator checks `snhc export` output (tests/engine/test_gltf*.py); pyright
    # type-checks the package (tools/typecheck.sh).
    missing=()
    for tool in gltf-validator@2.0.0-dev.3.10 pyright@1.1.414; do
      grep -qs "\"version\": \"${tool##*@}\"" ".node/node_modules/${tool%@*}/package.json" \
        || missing+=("$tool")
    done
    if [ ${#missing[@]} -gt 0 ]; then
      if ! command -v npm >/dev/null 2>&1; then
        $sudo_cmd apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq nodejs npm >/dev/null
      fi
      echo "setup: installing ${missing[*]} into .node"
      npm install -q --prefix .node --no-audit --no-fund --save-exact "${missing[@]}" >/dev/null
    fi
    .venv/bin/ruff check .
    bash tools/typecheck.sh  # mypy, then pyright, on the whole package
    exec .venv/bin/python -m pytest -q "$@" ;;
  *)
    echo "usage: bash tools/setup.sh run|live|test" >&2; exit 2 ;;
esac
