#!/usr/bin/env bash
# Learning curves to 20000 training episodes in the original code's world (the thesis preset's new default):
# `default` ada-step, AS n = 5 ada-step and `default` 1-step, 3 seeds each (bench/saturation_study.py --study
# curves: budget=local's evaluations, 1 torch thread and 1 MuJoCo thread per run, MLflow experiment
# "curves-20k-original"). Two queues, one per core, under nice 19; every run resumes from its last checkpoint
# (resume=auto), so running this again continues where it stopped and skips finished runs.
#   bench/curves_20k_original.sh                # run (for days, in the background: nohup ... &)
#   bench/curves_20k_original.sh --table-only   # bench/results/saturation_study/curves_20k.md from what has run so far
set -euo pipefail
cd "$(dirname "$0")/.."
study=(.venv/bin/python bench/saturation_study.py --study curves)
if [ "${1:-}" = "--table-only" ]; then
  exec "${study[@]}" --table-only
fi
mkdir -p bench/logs
queue() { for item in "$@"; do nice -n 19 "${study[@]}" --rows "${item%:*}" --seeds "${item#*:}"; done; }
# seed 0 of every configuration first, so each has one run at 20000 episodes as early as possible
queue default_ada:0 default_1step:0 default_ada:1 default_1step:2 as5_ada:2 > bench/logs/curves_20k_queue1.log 2>&1 &
queue as5_ada:0 as5_ada:1 default_ada:2 default_1step:1 > bench/logs/curves_20k_queue2.log 2>&1 &
wait
"${study[@]}" --table-only
