#!/usr/bin/env bash
# Builds docker/Dockerfile with a daemonless builder (podman) and runs `budget=smoke` in the image, with the
# README's command; checks that every output (runs/, mlflow.db, mlartifacts/) is in the mounted directory and
# that the image's default command prints the platform's usage.
#   docker/smoke.sh
#   TORCH_WHEELS=/dir/with/torch/wheel docker/smoke.sh   # no PyTorch CPU index here: the CPU wheel from disk
# PIP_CERT (pip's CA bundle, when set) is mounted into the build for pip there.
# Without a reachable image registry the base image is made from Debian's packages (debootstrap) and imported
# under the name the Dockerfile expects. Where the OCI runtime cannot start containers (inside another
# container without the right to set rlimits: crun's "setrlimit RLIMIT_NPROC: Operation not permitted"), the
# build runs with chroot isolation and the image is run by `buildah run --isolation chroot`, with the image's
# own environment, user and working directory. Logs and the listing of the mounted directory go to
# bench/results/container_smoke/.
set -euo pipefail
cd "$(dirname "$0")/.."
engine=${ENGINE:-podman}
tag=${TAG:-localhost/hrl-platform:cpu}
base=debian:bookworm-slim
results=bench/results/container_smoke
commit=$(git rev-parse HEAD)
mkdir -p "$results"

if ! "$engine" image exists "$base" && ! timeout 120 "$engine" pull -q "docker.io/library/$base"; then
  echo "no registry: building $base from Debian's packages (debootstrap)"
  rootfs=$(mktemp -d)
  debootstrap --variant=minbase bookworm "$rootfs" http://deb.debian.org/debian > "$results/debootstrap.log" 2>&1
  printf '%s\n' "deb http://deb.debian.org/debian bookworm main" "deb http://deb.debian.org/debian bookworm-updates main" \
    "deb http://deb.debian.org/debian-security bookworm-security main" > "$rootfs/etc/apt/sources.list"
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
  tar -C "$rootfs" -c . | "$engine" import - "$base"
  rm -rf "$rootfs"
fi

build=(--isolation=chroot --network=host -f docker/Dockerfile -t "$tag" --build-arg TORCH=cpu --build-arg GIT_COMMIT="$commit")
if [ -n "${TORCH_WHEELS:-}" ]; then
  build+=(--volume "$(realpath "$TORCH_WHEELS"):/wheels:ro" --build-arg PIP_FIND_LINKS=/wheels --build-arg TORCH_INDEX_URL=https://pypi.org/simple)
fi
if [ -n "${PIP_CERT:-}" ]; then  # pip's CA bundle here (a TLS-re-signing proxy): the build's pip needs it too
  build+=(--volume "$(realpath "$PIP_CERT"):/run/host-ca.crt:ro" --build-arg PIP_CERT=/run/host-ca.crt)
fi
start=$(date +%s)
"$engine" build "${build[@]}" . > "$results/build.log" 2>&1 || { tail -30 "$results/build.log"; exit 1; }
echo "image built in $(( $(date +%s) - start )) s: $("$engine" image inspect "$tag" --format '{{.Size}}') bytes" | tee "$results/summary.txt"

data=$(mktemp -d)
chmod 777 "$data"  # writable for the image's own user too (uid 1000) where --user cannot be given
# in_image ARGS...: the image's command line, with $data mounted at /data.
if "$engine" run --rm --network=host "$tag" true 2> "$results/oci_runtime.txt"; then
  in_image() { "$engine" run --rm --network=host --user "$(id -u):$(id -g)" -v "$data:/data" "$tag" "$@"; }
else
  container=$(buildah from "$tag")
  trap 'buildah rm "$container" > /dev/null' EXIT
  in_image() { buildah run --isolation chroot --network=host -v "$data:/data" "$container" -- "$@"; }
  echo "podman run: $(tail -1 "$results/oci_runtime.txt"); running with buildah run --isolation chroot" | tee -a "$results/summary.txt"
fi
[ "$("$engine" image inspect "$tag" --format '{{json .Config.Cmd}}')" = '["python","-m","platform","help"]' ]
in_image python -m platform help > "$results/default_command.txt"
grep -q "python -m platform sweep=" "$results/default_command.txt"
start=$(date +%s)
in_image python -m platform budget=smoke progress=false threads=1 env.num_threads=1 > "$results/smoke_run.log" 2>&1 \
  || { tail -30 "$results/smoke_run.log"; exit 1; }
echo "budget=smoke in the image: $(( $(date +%s) - start )) s" | tee -a "$results/summary.txt"
(cd "$data" && find . -maxdepth 3 | sort) > "$results/mounted_dir.txt"
for expected in mlflow.db mlartifacts runs/hrl-platform; do
  [ -e "$data/$expected" ] || { echo "missing in the mounted directory: $expected" >&2; exit 1; }
done
ls "$data"/runs/hrl-platform/*/finished.json > /dev/null
.venv/bin/python - "$data/mlflow.db" "$commit" <<'PY' | tee -a "$results/summary.txt"
import sys
from mlflow import MlflowClient
client = MlflowClient(f"sqlite:///{sys.argv[1]}")
run = client.search_runs([client.get_experiment_by_name("hrl-platform").experiment_id])[0]
assert run.info.status == "FINISHED" and run.data.tags["git_commit"] == sys.argv[2], (run.info.status, run.data.tags)
print(f"MLflow run {run.info.run_id} FINISHED in the mounted store, git_commit={run.data.tags['git_commit']}")
PY
rm -rf "$data"
