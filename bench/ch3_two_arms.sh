#!/bin/bash
# The two-arm experiment (option 1, A and C) as sweeps/ch3_two_arms.yaml sets it, niced; log, wall-clock,
# figures and findings go to bench/results/ch3_two_arms/.
set -e
cd "$(dirname "$0")/.."
out=bench/results/ch3_two_arms
mkdir -p $out
start=$(date +%s)
nice -n 19 .venv/bin/python -m platform sweep=ch3_two_arms "$@" > $out/sweep.log 2>&1
echo "wall_s=$(( $(date +%s) - start )) command: python -m platform sweep=ch3_two_arms $*" >> $out/sweep.log
cp runs/ch3_two_arms/_report/* $out/
