#!/bin/bash
# Figs. 3.4 and 3.5 at the `local` training budget (100 batches per network), one process at a time, niced;
# each grid's log, wall-clock, figure and findings go to bench/results/ch3_fig_3_<k>/.
#   bench/ch3_grids.sh [encoders_training=thesis ...]
set -e
cd "$(dirname "$0")/.."
for figure in 4 5; do
  out=bench/results/ch3_fig_3_$figure
  mkdir -p $out
  start=$(date +%s)
  nice -n 19 .venv/bin/python -m platform sweep=ch3_fig_3_$figure "$@" > $out/sweep.log 2>&1
  echo "wall_s=$(( $(date +%s) - start )) command: python -m platform sweep=ch3_fig_3_$figure $*" >> $out/sweep.log
  cp runs/ch3_fig_3_$figure/_report/* $out/
done
