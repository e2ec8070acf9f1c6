# Image for cluster runs: torch 2.13.0 (pinned), MuJoCo with headless EGL rendering, the platform.
#   docker build -f docker/Dockerfile -t hrl-platform .
#   docker run --rm -v $PWD/runs:/app/runs hrl-platform python -m platform budget=smoke
FROM python:3.11-slim

RUN apt-get update \
 && apt-get install -y --no-install-recommends git libegl1 libgl1 libglib2.0-0 \
 && rm -rf /var/lib/apt/lists/*

ENV MUJOCO_GL=egl PYTHONUNBUFFERED=1
WORKDIR /app
# The pinned torch first, so the project's own dependency on it installs nothing more.
RUN pip install --no-cache-dir torch==2.13.0
COPY pyproject.toml ./
COPY platform ./platform
COPY components ./components
COPY conf ./conf
COPY sweeps ./sweeps
RUN pip install --no-cache-dir -e .
# Run from /app so that `python -m platform` is this package (it keeps the stdlib platform API intact).
CMD ["python", "-m", "platform", "--help"]
