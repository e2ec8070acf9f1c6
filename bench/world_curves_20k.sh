#!/usr/bin/env bash
# Issue 5's learning curves to 20000 training episodes on arm_buttons (one seed, thesis preset, 1 torch
# thread and 1 MuJoCo thread each): default with ada-step and AS n = 5 with ada-step, each continuing its
# finished 12000-episode local-budget run (extend_from gives the same run as a fresh 20000-episode start),
# and default with standard targets (preset=standard) from scratch. Two queues, one per core of this
# machine; WAIT_FOR_1/WAIT_FOR_2 are optional PIDs each queue waits for first. Results: MLflow experiment
# "local-budget" in ./mlflow.db, run dirs under runs/local-budget/, logs in bench/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
common=(budget=local budget.episodes=20000 threads=1 env.num_threads=1 progress=false tracking.experiment=local-budget
        experiment=previous_defaults network.init=torch_default)  # measured in the previous world and learner, before glorot-uniform
wait_for() { if [ -n "${1:-}" ]; then while kill -0 "$1" 2>/dev/null; do sleep 20; done; fi; }
run() { local log=$1; shift; /usr/bin/time -v .venv/bin/python -m platform "${common[@]}" "$@" > "bench/logs/$log.log" 2>&1; }
(
  wait_for "${WAIT_FOR_1:-}"
  run curve20k_default extend_from=runs/local-budget/704b97fd66f5e7d0
  run curve20k_as agent=as extend_from=runs/local-budget/a407c3990c2f505a
) &
(
  wait_for "${WAIT_FOR_2:-}"
  run curve20k_default_standard preset=standard
) &
wait
