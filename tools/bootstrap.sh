#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in ./.venv and install everything,
# in the order the OpenMMLab stack needs. Idempotent: when the requirement files have not
# changed since the last successful run, it only checks and returns in seconds.
#
#   bash tools/bootstrap.sh          # CPU environment (default)
#   VENV=/path/to/env bash tools/bootstrap.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VENV:-$root/.venv}"
python="${PYTHON:-python3.11}"
command -v "$python" >/dev/null 2>&1 || python=python3
req="$root/requirements"
stamp="$venv/.asyncdepth-bootstrap"
digest="$(cat "$req"/*.txt "$root/setup.py" | sha256sum | cut -d' ' -f1)"

say() { printf '[bootstrap] %s\n' "$*"; }

if [[ -f "$stamp" && "$(cat "$stamp")" == "$digest" ]] && "$venv/bin/python" -c "import asyncdepth_plugin" 2>/dev/null; then
    say "environment in $venv is up to date"
    exit 0
fi

start=$(date +%s)
if [[ ! -x "$venv/bin/python" ]]; then
    say "creating virtual environment $venv ($("$python" --version))"
    "$python" -m venv "$venv"
fi
pip=("$venv/bin/python" -m pip install --disable-pip-version-check)
pinned=(-c "$req/constraints.txt")

say "1/5 pip and build tools"
"${pip[@]}" -q --upgrade "pip==25.1.1"
"${pip[@]}" -q "${pinned[@]}" -r "$req/build.txt"
say "2/5 torch (CPU build)"
"${pip[@]}" -q "${pinned[@]}" -r "$req/torch-cpu.txt"
say "3/5 pinned runtime dependencies"
"${pip[@]}" -q "${pinned[@]}" -r "$req/runtime.txt" -r "$req/tests.txt"
if ! "$venv/bin/python" -c "import mmcv.ops" 2>/dev/null; then
    say "4/5 mmcv 2.1.0 with ops: built from source against this torch."
    say "    The first build compiles 77 C++ units and took about 10 minutes on 2 cores here;"
    say "    pip caches the wheel, so later installs on this machine take seconds."
fi
MMCV_WITH_OPS=1 FORCE_CUDA=0 MAX_JOBS="${MAX_JOBS:-2}" \
    "${pip[@]}" -q --no-build-isolation --no-deps -r "$req/openmmlab.txt"
say "5/5 asyncdepth_plugin (editable)"
"${pip[@]}" -q --no-build-isolation --no-deps -e "$root"
"$venv/bin/python" -c "import asyncdepth_plugin, mmcv.ops, mmdet3d; print('[bootstrap] import check ok: mmdet3d', mmdet3d.__version__)"
echo "$digest" > "$stamp"
say "done in $(( $(date +%s) - start )) s"
