#!/usr/bin/env bash
# Issue 2's measurement: the default agent (thesis preset, ada-step) at the local budget on arm_buttons,
# with the 4-button thesis layout and with a one-button layout, one seed each, run side by side
# (1 torch thread and 1 MuJoCo thread each on this 2-core machine). Results: MLflow experiment
# "local-budget" in ./mlflow.db, run dirs under runs/local-budget/, logs in bench/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
common=(budget=local threads=1 env.num_threads=1 progress=false tracking.experiment=local-budget
        experiment=previous_defaults network.init=torch_default)  # measured in the previous world and learner, before glorot-uniform
.venv/bin/python -m platform "${common[@]}" > bench/logs/local_4buttons.log 2>&1 &
.venv/bin/python -m platform "${common[@]}" '+env.actuators=[{kind:button,position:[0.65,0.0,0.0]}]' > bench/logs/local_1button.log 2>&1 &
wait
