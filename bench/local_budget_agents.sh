#!/usr/bin/env bash
# Issue 3's measurement: AS n = 5, BN (|z| = 5, p_noise_on_z = 0.5) and H-TD3 at the local budget on
# arm_buttons (thesis preset, ada-step, seed 0), 1 torch thread and 1 MuJoCo thread each: AS on its own,
# BN then H-TD3 beside it (this 2-core machine also ran the quick grid meanwhile). Results: MLflow
# experiment "local-budget" in ./mlflow.db, run dirs under runs/local-budget/, logs in bench/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
common=(budget=local threads=1 env.num_threads=1 progress=false tracking.experiment=local-budget
        experiment=previous_defaults network.init=torch_default)  # measured in the previous world and learner, before glorot-uniform
/usr/bin/time -v .venv/bin/python -m platform "${common[@]}" agent=as > bench/logs/local_as.log 2>&1 &
for agent in bn htd3; do
  /usr/bin/time -v .venv/bin/python -m platform "${common[@]}" agent=$agent > bench/logs/local_$agent.log 2>&1
done
wait
