"""Launchers for a sweep's runs: in-process, or k local worker processes behind an MLflow server."""
from __future__ import annotations

import contextlib
import json
import socket
import subprocess
import sys
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from omegaconf import OmegaConf, open_dict

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@contextlib.contextmanager
def local_tracking_server(backend_uri: str, artifacts_dir: Path, startup_timeout_s: float = 120):
    """An MLflow server on 127.0.0.1 over `backend_uri` for as long as the block runs; yields its URI."""
    port = free_port()
    artifacts_dir.mkdir(parents=True, exist_ok=True)
    log = open(artifacts_dir.parent / f"mlflow-server-{port}.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "mlflow", "server", "--host", "127.0.0.1", "--port", str(port),
         "--backend-store-uri", backend_uri, "--default-artifact-root", artifacts_dir.as_uri(), "--workers", "1"],
        stdout=log, stderr=subprocess.STDOUT,
    )
    uri = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + startup_timeout_s
        while True:
            try:
                urllib.request.urlopen(f"{uri}/health", timeout=2)
                break
            except OSError:
                if server.poll() is not None or time.time() > deadline:
                    raise RuntimeError(f"MLflow server did not start; see {log.name}") from None
                time.sleep(0.5)
        yield uri
    finally:
        server.terminate()
        server.wait(timeout=30)
        log.close()


def run_in_worker(key: str, cfg, tags: dict[str, str], tracking_uri: str) -> int:
    """One run in a fresh `python -m platform.worker` process; returns its exit code."""
    cfg = cfg.copy()
    with open_dict(cfg):
        cfg.tracking.uri = tracking_uri
        cfg.progress = False
    launch_dir = Path(cfg.output_dir).resolve() / cfg.tracking.experiment / "_launch"
    launch_dir.mkdir(parents=True, exist_ok=True)
    config_file, tags_file = launch_dir / f"{key}.yaml", launch_dir / f"{key}.tags.json"
    config_file.write_text(OmegaConf.to_yaml(cfg))
    tags_file.write_text(json.dumps(tags))
    with open(launch_dir / f"{key}.log", "w") as log:
        return subprocess.run([sys.executable, "-m", "platform.worker", str(config_file), str(tags_file)],
                              cwd=ROOT, stdout=log, stderr=subprocess.STDOUT).returncode


def launch_local(jobs: list[tuple], workers: int, tracking_uri: str) -> list[int]:
    """`jobs` are (run key, cfg, tags). Exit codes in job order (0 for in-process runs, which raise instead)."""
    if workers <= 1:
        from platform.run import run

        for _, cfg, tags in jobs:
            run(cfg, extra_tags=tags)
        return [0] * len(jobs)
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda job: run_in_worker(*job, tracking_uri), jobs))
