#!/usr/bin/env bash
# Create .venv/ in the repository root and install synthgen with everything it needs.
# Safe to run again: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3.11}
command -v "$PYTHON" >/dev/null 2>&1 || PYTHON=python3
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "synthgen needs Python 3.11 (bpy 5.0.1 is built for it); found $("$PYTHON" --version)" >&2
    exit 1
fi

# the raster backend renders headless through EGL on Mesa's software rasterizer
if ! ldconfig -p | grep -q 'libEGL_mesa.so.0' || ! ldconfig -p | grep -q 'libGL.so.1'; then
    echo "installing EGL/Mesa (apt)"
    apt-get update -qq && apt-get install -y -qq libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    echo "creating .venv"
    "$PYTHON" -m venv .venv
fi
PIP=(.venv/bin/python -m pip install --quiet --disable-pip-version-check)
# torch first, pinned to the CPU build, so that nothing later resolves a CUDA build
if ! .venv/bin/python -c 'import torch' 2>/dev/null; then
    echo "installing torch (CPU)"
    "${PIP[@]}" "torch==2.13.0"
fi
echo "installing synthgen and its dependencies"
"${PIP[@]}" -e ".[train,test,ray,people]"
# pyrender pins PyOpenGL 3.1.0; 3.1.7 (no deps) also works with OSMesa, the fallback platform
"${PIP[@]}" --no-deps "PyOpenGL==3.1.7"
# --people anny needs anny's model cache (~1.4 GB in $ANNY_CACHE_DIR or ~/.cache/anny, about a minute, once)
.venv/bin/python -m synthgen.assets.bodies.build_cache
.venv/bin/python -c 'import synthgen, bpy, cv2, OpenEXR, torch, av; print("synthgen", synthgen.__version__, "ready in .venv")'
