#!/usr/bin/env bash
# The GPU check (bench/speed/gpu_check.py): a device=cuda smoke of the update path, CPU-vs-CUDA equivalence of 10 updates,
# and updates/s eager, compiled and as CUDA graphs; results in $OUT/gpu_check.json (bench/results/ without $OUT).
# Under 8 minutes on an H100. Where tensordict, torchrl, omegaconf or hydra are missing (a GPU machine with torch
# alone), it installs the wheels of bench/speed/gpu_wheels.txt from .whl/ (bench/speed/gpu_wheels.sh downloads them; .whl/ is
# git-ignored, so copy it along with the repository). Give it at least 540 s: it stops itself at 470 s.
#   bash bench/speed/gpu_check.sh          on the GPU machine, from the repository root
#   bash bench/speed/gpu_check.sh --cpu    checks the script here, on the CPU, with small counts
# Other arguments go to bench/speed/gpu_check.py (--k, --modes, --budget-s).
set -uo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
[ -x .venv/bin/python ] && [ "${1:-}" = "--cpu" ] && PYTHON=.venv/bin/python
if ! "$PYTHON" -c "import tensordict, torchrl, hydra" 2>/dev/null; then
    ls .whl/*.whl >/dev/null 2>&1 || { echo "no .whl/: run bench/speed/gpu_wheels.sh first and carry .whl" >&2; exit 2; }
    "$PYTHON" -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target /tmp/site .whl/*.whl || exit
    export PYTHONPATH=/tmp/site
fi
export PYTHONUNBUFFERED=1 RL_LOGGING_LEVEL=WARNING
OUT=${OUT:-bench/results}
mkdir -p "$OUT"
if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/gpu_check_nvidia_smi.txt"
fi
log="$OUT/gpu_check.log"
[ "${1:-}" = "--cpu" ] && log="$OUT/gpu_check_cpu.log"
timeout 470 "$PYTHON" bench/speed/gpu_check.py --out "$OUT" "$@" 2>&1 | tee "$log"
