#!/usr/bin/env bash
# Sets everything up on a fresh machine (virtual env, the pinned CPU build of torch first, the project),
# then either runs the main job or the test suite:
#   ./quickstart.sh run [hydra overrides...]    e.g. ./quickstart.sh run budget=smoke
#   ./quickstart.sh test [pytest args...]      no args: the whole suite as CI runs it, on every core
set -euo pipefail
cd "$(dirname "$0")"
mode=${1:?usage: ./quickstart.sh run|test [args...]}
shift

python=${PYTHON:-python3.11}
command -v "$python" >/dev/null || python=python3
if [ ! -x .venv/bin/python ]; then
  "$python" -m venv .venv
fi
# Reinstall only when the dependencies changed: pip takes ~20 s even when everything is satisfied.
stamp=.venv/.installed-$(sha1sum pyproject.toml | cut -c1-12)
if [ ! -e "$stamp" ]; then
  .venv/bin/python -m pip install -q --upgrade pip
  # The pinned CPU build lies on local disk; an unpinned torch would pull a multi-GB CUDA build.
  .venv/bin/python -m pip install -q torch==2.13.0
  .venv/bin/python -m pip install -q -e ".[dev]"
  rm -f .venv/.installed-* && touch "$stamp"
fi

export MUJOCO_GL=${MUJOCO_GL:-egl}   # headless rendering on the CPU
case "$mode" in
  run) exec .venv/bin/python -m platform "$@" ;;
  test)
    # tests/test_launchers.py starts a one-node SLURM cluster on loopback from Debian's packages.
    if ! command -v sbatch >/dev/null; then
      echo "installing SLURM and munge for the launcher tests (apt-get)"
      sudo=$([ "$(id -u)" -eq 0 ] || echo sudo)
      $sudo apt-get update -qq
      $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
    fi
    # Without arguments, the suite as CI runs it (.ci/run): one worker per core, one test file at a time each
    # (--dist loadfile), so that a file's module fixtures (the SLURM cluster, the finished runs its tests resume)
    # are made once, in one worker, as in a serial run.
    [ $# -gt 0 ] || set -- -q -ra --durations=15 --numprocesses=auto --dist=loadfile
    exec .venv/bin/python -m pytest "$@" ;;
  *) echo "usage: ./quickstart.sh run|test [args...]" >&2; exit 2 ;;
esac
