#!/usr/bin/env bash
# Issue 4's measurement: the whole Table 6.1 grid through the real command, 2 seeds, budget `quick`,
# in-process on one core (1 torch thread, 1 MuJoCo thread). The report is written at the end to
# runs/htd3_grid/_report/ and logged on the sweep's parent run in MLflow experiment "htd3_grid".
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/time -v .venv/bin/python -m platform sweep=htd3_grid budget=quick seeds=2 threads=1 env.num_threads=1 progress=false \
  network.init=torch_default  # measured before the thesis's glorot-uniform became the default
