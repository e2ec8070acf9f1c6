# Image of the platform for machines and clusters that run containers (Apptainer: docker/apptainer.def).
#   docker build -f docker/Dockerfile --build-arg TORCH=cpu --build-arg GIT_COMMIT="$(git rev-parse HEAD)" -t hrl-platform:cpu .
#   mkdir -p out && docker run --rm --user "$(id -u):$(id -g)" -v "$PWD/out:/data" hrl-platform:cpu python -m platform budget=smoke
# Every output lands in the mounted /data, the working directory: runs/, mlflow.db and mlartifacts/.
# The code lives in /opt/hrl-platform, first on PYTHONPATH, so `python -m platform` is this package from any
# directory (it keeps the standard library's platform API intact).
#
# TORCH picks the build target:
#   cpu  (default) torch 2.13.0 from PyTorch's CPU wheel index: for CPU nodes
#   cuda           torch 2.13.0 as PyPI ships it, the CUDA build (several GB), for GPU nodes (`device=auto` picks the GPU)
# TORCH_INDEX_URL replaces the index of either target, and PIP_FIND_LINKS adds a directory of wheels (e.g. a
# CPU torch wheel on local disk, mounted at build time) for machines that cannot reach PyTorch's index;
# PIP_CERT is a CA bundle (mounted at build time) for networks whose proxy re-signs TLS.
ARG BASE_IMAGE=debian:bookworm-slim
FROM ${BASE_IMAGE}

# Versions pinned to bookworm's current ones (`apt-cache policy <package>` shows the candidate to pin).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      python3.11=3.11.2-6+deb12u9 python3.11-venv=3.11.2-6+deb12u9 \
      libegl1=1.6.0-1 libegl-mesa0=22.3.6-1+deb12u2 libgl1=1.6.0-1 libopengl0=1.6.0-1 \
 && rm -rf /var/lib/apt/lists/*

ENV VIRTUAL_ENV=/opt/venv PATH=/opt/venv/bin:$PATH MUJOCO_GL=egl PYTHONUNBUFFERED=1 \
    PYTHONPATH=/opt/hrl-platform MPLCONFIGDIR=/tmp/matplotlib
RUN python3.11 -m venv /opt/venv

ARG TORCH=cpu
ARG TORCH_INDEX_URL=
ARG PIP_FIND_LINKS
ARG PIP_CERT
# The pinned torch first, so the project's own dependency on it installs nothing more.
RUN case "$TORCH" in \
      cpu) index=https://download.pytorch.org/whl/cpu ;; \
      cuda) index=https://pypi.org/simple ;; \
      *) echo "TORCH must be cpu or cuda, not '$TORCH'" >&2; exit 1 ;; \
    esac \
 && pip install --no-cache-dir --index-url "${TORCH_INDEX_URL:-$index}" torch==2.13.0

# The project's dependencies before its code, so that a code change rebuilds only the layers below. The code
# itself is found through PYTHONPATH (an installed `platform` would lose to the standard library's).
WORKDIR /opt/hrl-platform
COPY pyproject.toml ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" \
      > /tmp/requirements.txt \
 && pip install --no-cache-dir -r /tmp/requirements.txt && rm /tmp/requirements.txt
COPY platform ./platform
COPY components ./components
COPY conf ./conf
COPY sweeps ./sweeps

# The commit the image was built from: runs in it are tagged with it (platform/tracking.py:git_info), since
# the image holds no .git.
ARG GIT_COMMIT=unknown
LABEL org.opencontainers.image.revision=$GIT_COMMIT org.opencontainers.image.title=hrl-platform
ENV HRL_GIT_COMMIT=$GIT_COMMIT

# Not root, so that the files a run writes on the host are not root's; `--user "$(id -u):$(id -g)"` makes them
# the caller's, and /data is writable whichever user runs.
RUN useradd --create-home --uid 1000 hrl && mkdir -p /data && chmod 1777 /data
USER 1000
WORKDIR /data
CMD ["python", "-m", "platform", "help"]
