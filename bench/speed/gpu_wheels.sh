#!/usr/bin/env bash
# Downloads bench/speed/gpu_wheels.txt's packages as CPython 3.12 manylinux wheels into .whl/ (git-ignored through
# .git/info/exclude: `echo /.whl/ >> .git/info/exclude`), for bench/speed/gpu_check.sh on a machine without a package index.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-.venv/bin/python}
mkdir -p .whl
platforms=()
for p in manylinux_2_28_x86_64 manylinux_2_27_x86_64 manylinux_2_17_x86_64 manylinux2014_x86_64 manylinux1_x86_64 any; do
    platforms+=(--platform "$p")
done
grep -v '^#' bench/speed/gpu_wheels.txt | grep -v '^antlr4' | xargs "$PYTHON" -m pip download --no-deps --only-binary=:all: \
    --python-version 3.12 --implementation cp "${platforms[@]}" -d .whl
# pure Python, published as a source archive only: build its wheel here
"$PYTHON" -m pip wheel --no-deps -w .whl "$(grep '^antlr4' bench/speed/gpu_wheels.txt)"
rm -f .whl/*.tar.gz
du -sh .whl
