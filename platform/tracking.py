"""Run tracking: a local run directory (the source of truth) mirrored into MLflow (for the UI).

Every metric line is written and fsynced to `run_dir/metrics.jsonl` before MLflow sees it, so a kill
or an unreachable tracking server never loses data and training never dies because of logging.
MLflow is imported lazily: the CLI imports this module at start-up and `import mlflow` costs seconds.
"""

from __future__ import annotations

import contextlib
import copy
import fcntl
import functools
import hashlib
import json
import logging
import os
import socket
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from platform.paths import ROOT
from typing import Any

import numpy as np
from omegaconf import DictConfig, ListConfig, OmegaConf

MAX_PARAM_VALUE_LENGTH = 6000  # mlflow.utils.validation.MAX_PARAM_VAL_LENGTH
MAX_PARAMS_PER_BATCH = 100  # MAX_PARAMS_TAGS_PER_BATCH
MAX_METRICS_PER_BATCH = 1000
RUN_KEY_EXCLUDE = (
    "tracking",
    "resume",
    "extend_from",
    "progress",
    "launcher",
    "hydra",
    "output_dir",
    "threads",
    "seeds_per_process",
    "seed_updates",
    "device",
)  # where and how, not what
# Config keys added after runs had been measured, each with the value that reproduces those runs. A config that holds
# exactly that value hashes as if the key did not exist, so the measured runs keep their keys (and their resumes).
# A top-level key has the group None.
KEYS_ADDED_LATER = {
    (None, "precision"): "fp32",
    ("network", "init"): "torch_default",
    # the learner options of the thesis code and of TD3 (conf/agent/td3.yaml, conf/exploration/bernoulli_gaussian.yaml)
    ("agent", "actor_first_round"): 0,
    ("agent", "actor_loss_reduction"): "mean",
    ("agent", "actor_critics"): "mean",
    ("agent", "critic_loss"): "huber",
    ("agent", "target_smoothing_noise"): "truncated_normal",
    ("agent", "target_smoothing_clip"): 0.5,
    ("agent", "clip_smoothed_action"): True,
    ("agent", "target_update"): "every_step",
    ("agent", "optimizer"): "torch_adam",
    ("agent", "schedule"): "rounds",
    ("agent", "update_every_steps"): 1,
    ("agent", "random_warmup_steps"): 0,
    ("exploration", "noise"): "truncated_normal",
    ("exploration", "noise_norm"): "before_clip",
    # the world before the Chapter 6 code's details (conf/experiment/previous_defaults.yaml)
    ("env", "buttons"): "mechanical",
    ("env", "base_z"): 0.0,
    ("env", "home"): [0, -20, 0, 110, 0, 90, 0],
    ("env", "velocity_limit"): [85, 85, 100, 75, 130, 135, 135],
    ("env", "torque_limit"): [320, 320, 176, 176, 110, 40, 40],
    ("env", "kv"): [86, 86, 40, 54, 19, 6.8, 6.8],
    ("env", "armature"): [0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1],
    ("env", "gravity_compensation"): True,
    ("env", "state_scales"): "limits",
    # Chapter 3: option 1 (section 3.3.7) was the two-arms data's only vision pathway
    ("encoders_data", "vision"): "conv",
    # Chapter 3: the two-arms data's first camera (components/encoders/realistic.py: FIRST_CAMERA)
    ("encoders_data", "camera_distance"): 3.4,
    ("encoders_data", "camera_height"): 0.8,
    ("encoders_data", "fovy"): 40,
    # Chapter 3: the two-arms frames in [-1, 1], before z-scoring them was an option
    ("encoders_data", "standardize_frames"): False,
}
METRICS_FILE = "metrics.jsonl"


def _plain(cfg: Any) -> Any:
    """OmegaConf containers -> plain resolved dicts/lists, so hashing and JSON see real values."""
    if isinstance(cfg, (DictConfig, ListConfig)):
        return OmegaConf.to_container(cfg, resolve=True)
    return cfg


def flatten_config(cfg: Mapping | DictConfig) -> dict[str, str]:
    """Dotted-key string params for MLflow; lists stay one JSON value, long values are truncated."""
    flat: dict[str, str] = {}

    def walk(node: Mapping, prefix: str) -> None:
        for key, value in node.items():
            name = f"{prefix}{key}"
            if isinstance(value, Mapping) and value:
                walk(value, f"{name}.")
            else:
                text = json.dumps(value, default=str) if isinstance(value, (Mapping, list, tuple)) else str(value)
                flat[name] = text[:MAX_PARAM_VALUE_LENGTH]

    walk(_plain(cfg), "")
    return flat


def run_key(resolved_cfg: Mapping | DictConfig, seed: int, exclude: Iterable[str] = RUN_KEY_EXCLUDE) -> str:
    """Identity of an experiment run: same config and seed -> same key, whatever the tracking/launch setup."""
    excluded = set(exclude)
    cfg = {k: v for k, v in _plain(resolved_cfg).items() if k not in excluded}
    for (group, key), value_before_the_key_existed in KEYS_ADDED_LATER.items():
        if group is None and key in cfg and cfg[key] == value_before_the_key_existed:
            del cfg[key]
        elif isinstance(cfg.get(group), dict) and cfg[group].get(key) == value_before_the_key_existed:
            cfg[group] = {k: v for k, v in cfg[group].items() if k != key}
    payload = json.dumps({"config": cfg, "seed": int(seed)}, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def git_info(repo_dir: str | Path) -> dict[str, str]:
    """Commit and dirtiness of the code that ran; "unknown" where git cannot tell (no git, not a repo).

    Without git, the commit is HRL_GIT_COMMIT's, which an image built from a commit sets (docker/Dockerfile)."""

    def git(*args: str) -> str | None:
        try:
            result = subprocess.run(
                ["git", "-C", str(repo_dir), *args], capture_output=True, text=True, timeout=10, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return result.stdout.strip()

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain")
    return {
        "git_commit": commit or os.environ.get("HRL_GIT_COMMIT") or "unknown",
        "git_dirty": "unknown" if status is None else str(bool(status)).lower(),
    }


def environment_tags() -> dict[str, str]:
    """What a run's floating-point results depend on besides its config: runs are identical only on the same
    CPU model with the same library versions and thread count (README, "What deterministic means")."""

    def version(package: str) -> str:
        try:
            return metadata.version(package)
        except metadata.PackageNotFoundError:
            return "absent"

    cpu_model = "unknown"
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu_model = line.partition(":")[2].strip()
                break
    return {
        "cpu_model": cpu_model,
        "cpu_count": str(os.cpu_count()),
        "python_version": sys.version.split()[0],
        **{
            f"{package.replace('-', '_')}_version": version(package)
            for package in ("torch", "mujoco", "dm-control", "numpy")
        },
    }


# MLflow 3's experiment kind: what the UI's experiment-kind selector shows ("custom model development"), so the
# experiment is not taken for a GenAI one. Which view the UI opens is the address's `workflowType` (ui_address).
EXPERIMENT_KIND_TAG = ("mlflow.experimentKind", "custom_model_development")


UI_PORT = 5000  # `mlflow ui`'s own default; `tracking.ui_port` chooses another


def ui_address(experiment_id: str, base: str = f"http://127.0.0.1:{UI_PORT}") -> str:
    """The MLflow 3 UI page of an experiment's runs table in its "Model training" view. Without `workflowType`
    the UI opens in the view last chosen in that browser, at first the GenAI one ("Send your first trace")."""
    return f"{base}/#/experiments/{experiment_id}/runs?workflowType=machine_learning"


def how_to_open(tracking_uri: str, experiment_id: str, ui_port: int = UI_PORT) -> str:
    """How to see an experiment's runs: the `mlflow ui` command over a SQLite store on `ui_port`, then its page;
    a tracking server's page directly."""
    if not tracking_uri.startswith("sqlite:"):
        return ui_address(experiment_id, tracking_uri.rstrip("/"))
    mlflow = Path(sys.executable).parent / "mlflow"
    port = "" if ui_port == UI_PORT else f" --port {ui_port}"
    return (
        f"{mlflow if mlflow.exists() else 'mlflow'} ui --backend-store-uri {tracking_uri}{port}, "
        f"then {ui_address(experiment_id, f'http://127.0.0.1:{ui_port}')}"
    )


def running_scores(history: Iterable[Mapping], step: int) -> dict[str, float]:
    """Table 6.1's number so far: the mean of all evaluation success rates up to `step`, in percent, for both
    success definitions (score/success_mean, score/success_final_mean); a re-logged step counts once (its last
    value)."""
    by_step: dict[str, dict[int, float]] = {"success": {}, "success_final": {}}
    for record in history:
        for name, values in by_step.items():
            if record["step"] <= step and f"eval/{name}" in record["metrics"]:
                values[record["step"]] = record["metrics"][f"eval/{name}"]
    return {
        f"score/{name}_mean": 100.0 * sum(values.values()) / len(values) for name, values in by_step.items() if values
    }


def default_tracking_uri(root: str | Path) -> str:
    """The platform's default store: one sqlite file under `root` (absolute, so cwd does not matter)."""
    return f"sqlite:///{Path(root).resolve() / 'mlflow.db'}"


def read_metrics(run_dir: str | Path) -> list[dict]:
    """All records (`step`, `metrics`, `time`) of a run directory's metrics.jsonl in order, [] before the first;
    a torn last line (a run killed mid-write) is ignored."""
    path = Path(run_dir) / METRICS_FILE
    if not path.exists():
        return []
    lines = path.read_text().split("\n")[:-1]  # drops "" after the last newline, or a torn tail
    return [json.loads(line) for line in lines if line]


def latest_runs_by_key(tracking_uri: str, experiment: str, status: str | None = None) -> dict[str, Any]:
    """The most recent MLflow run (by start time) of each run key in `experiment`, of any status or only of
    `status`: with FINISHED, a run restarted from scratch that has not finished yet does not hide the finished
    result of the same config and seed. Read page by page, so no sweep is too large; {} if the experiment does
    not exist yet."""
    client = open_store(tracking_uri)
    found = client.get_experiment_by_name(experiment)
    if found is None:
        return {}
    latest: dict[str, Any] = {}
    token = None
    while True:
        page = client.search_runs(
            [found.experiment_id],
            filter_string=f"attributes.status = '{status}'" if status else "",
            order_by=["attributes.start_time ASC"],
            max_results=1000,
            page_token=token,
        )
        for run in page:
            if "run_key" in run.data.tags:
                latest[run.data.tags["run_key"]] = run
        token = page.token
        if not token:
            return latest


def _artifact_location(tracking_uri: str, experiment: str) -> str | None:
    """Artifacts next to a sqlite db (MLflow would put them under the cwd); servers choose their own."""
    if not tracking_uri.startswith("sqlite:///"):
        return None
    db_path = Path(tracking_uri.removeprefix("sqlite:///")).resolve()
    return (db_path.parent / "mlartifacts" / experiment).as_uri()


@contextlib.contextmanager
def _sqlite_creation_lock(tracking_uri: str):
    """Serialise the first use of a SQLite store across processes (a lock file beside it, `mlflow.db.lock`):
    two processes creating the same new database race in MLflow's schema migration ("Online migration
    expected to match one row", "No such index: 'index_jobs_function_status_creation_time'")."""
    if not tracking_uri.startswith("sqlite:///"):
        yield
        return
    lock_path = Path(tracking_uri[len("sqlite:///") :] + ".lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def open_store(tracking_uri: str):
    """An MlflowClient of `tracking_uri`. Making one creates a SQLite store that does not exist yet, migrations
    and all, so that happens under the store's creation lock: a second process opening it meanwhile waits."""
    _import_mlflow()  # its loggers quieted before the store's migrations log
    from mlflow import MlflowClient  # seconds to import: only when runs are read or written

    with _sqlite_creation_lock(tracking_uri):
        return MlflowClient(tracking_uri)


def _import_mlflow():
    # seconds to import: only when a run is tracked
    import mlflow

    # mlflow configures its loggers at import; quiet them (and alembic's migration chatter) afterwards.
    for name in ("mlflow", "alembic"):
        logging.getLogger(name).setLevel(logging.WARNING)
    # It logs a full traceback per failed db session; our one-line warning already carries the error.
    logging.getLogger("mlflow.store.db.utils").setLevel(logging.CRITICAL)
    return mlflow


@functools.cache
def _transient_errors() -> tuple[type[BaseException], ...]:
    """Errors worth a retry. requests' ConnectionError is an OSError; sqlite "database is locked"
    reaches us as sqlite3's or SQLAlchemy's OperationalError, or wrapped in an MlflowException."""
    # mlflow is imported only when a run is tracked
    from mlflow.exceptions import MlflowException
    from sqlalchemy.exc import OperationalError

    return (MlflowException, sqlite3.OperationalError, OperationalError, OSError)


def _warn(what: str, exc: BaseException) -> None:
    message = " ".join(str(exc).split())[:500]
    print(f"[tracking] warning: {what}: {type(exc).__name__}: {message}", file=sys.stderr, flush=True)


def _chunks(items: Sequence, size: int) -> Iterable[Sequence]:
    return (items[i : i + size] for i in range(0, len(items), size))


class RunTracker:
    """One run: metrics.jsonl in `run_dir` plus the MLflow run tagged with `run_key` (resumed if it exists).

    `retries` is the number of extra attempts per MLflow call, sleeping backoff_s * 2**attempt between them.
    """

    def __init__(
        self,
        tracking_uri: str,
        experiment: str,
        run_dir: Path,
        run_key: str,
        run_name: str,
        tags: dict[str, str],
        params: dict[str, str],
        retries: int = 5,
        backoff_s: float = 0.5,
    ):
        self.tracking_uri = tracking_uri
        self.experiment = experiment
        self.run_dir = Path(run_dir)
        self.run_key = run_key
        self.run_name = run_name
        self.tags = dict(tags)
        self.params = dict(params)
        self.retries = retries
        self.backoff_s = backoff_s
        self.run_id: str | None = None
        self.experiment_id: str | None = None
        self.resumed = False
        self._client = None
        self._pending: set[int] = set()  # steps in metrics.jsonl that MLflow has not acknowledged
        self._finished = False
        self._dropped: dict[tuple, dict] = {}  # records cut by truncate_history, by (step, metric names)

    @property
    def metrics_path(self) -> Path:
        return self.run_dir / METRICS_FILE

    # -- lifecycle ---------------------------------------------------------------------------------

    def start(self, resume: bool = True) -> str:
        """Resume the latest run tagged run_key (any status) or create one; raises if MLflow stays down.

        `resume=False` always creates a new MLflow run (a run restarted from scratch)."""
        mlflow = _import_mlflow()
        # This class is the only retry layer, so `retries`/`backoff_s` bound how long a dead server stalls.
        os.environ.setdefault("MLFLOW_HTTP_REQUEST_MAX_RETRIES", "0")
        mlflow.set_tracking_uri(self.tracking_uri)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self._drop_torn_tail()

        with _sqlite_creation_lock(self.tracking_uri):
            self._client = mlflow.MlflowClient(self.tracking_uri)
            experiment_id = self._retry(self._experiment_id)
        self.experiment_id = experiment_id
        tags = {
            "run_key": self.run_key,
            "host": socket.gethostname(),
            **git_info(ROOT),
            **environment_tags(),
            **self.tags,
        }
        existing = self._retry(self._latest_run, experiment_id) if resume else None
        if existing is None:
            run = self._retry(self._client.create_run, experiment_id, run_name=self.run_name, tags=tags)
            self.run_id = run.info.run_id
            self._log_batch(params=self.params)
            # A run directory that outlived its MLflow run (a new store, an extended run): MLflow gets its history.
            self._retry(self._send, self.metrics_history())
        else:
            # Params are already there, and MLflow refuses to change a logged param: skip them.
            self.run_id = existing.info.run_id
            self.resumed = True
            self._retry(self._client.update_run, self.run_id, status="RUNNING")
            self._log_batch(tags=tags)
        self._finished = False
        return self.run_id

    def _experiment_id(self) -> str:
        # mlflow is imported only when a run is tracked
        from mlflow.exceptions import MlflowException

        experiment = self._client.get_experiment_by_name(self.experiment)
        if experiment is None:
            try:
                return self._client.create_experiment(
                    self.experiment,
                    artifact_location=_artifact_location(self.tracking_uri, self.experiment),
                    tags=dict([EXPERIMENT_KIND_TAG]),
                )
            except MlflowException:
                # Another process may have created it between our lookup and create.
                experiment = self._client.get_experiment_by_name(self.experiment)
                if experiment is None:
                    raise
        if experiment.lifecycle_stage == "deleted":
            self._client.restore_experiment(experiment.experiment_id)
        if experiment.tags.get(EXPERIMENT_KIND_TAG[0]) != EXPERIMENT_KIND_TAG[1]:
            self._client.set_experiment_tag(experiment.experiment_id, *EXPERIMENT_KIND_TAG)
        return experiment.experiment_id

    def _latest_run(self, experiment_id: str):
        runs = self._client.search_runs(
            [experiment_id],
            filter_string=f"tags.run_key = '{self.run_key}'",
            order_by=["attributes.start_time DESC"],
            max_results=1,
        )
        return runs[0] if runs else None

    def _log_batch(self, params: Mapping[str, str] | None = None, tags: Mapping[str, str] | None = None) -> None:
        # mlflow is imported only when a run is tracked
        from mlflow.entities import Param, RunTag

        for chunk in _chunks([Param(k, str(v)) for k, v in (params or {}).items()], MAX_PARAMS_PER_BATCH):
            self._retry(self._client.log_batch, self.run_id, params=chunk)
        for chunk in _chunks([RunTag(k, str(v)) for k, v in (tags or {}).items()], MAX_PARAMS_PER_BATCH):
            self._retry(self._client.log_batch, self.run_id, tags=chunk)

    def finish(self, status: str = "FINISHED") -> None:
        """Flush pending metrics and set the terminal status; failures are warned about, never raised."""
        if self.run_id is None or self._finished:
            return
        self._finished = True
        if self._pending:
            try:
                self._retry(self._send, self._pending_records())
                self._pending.clear()
            except _transient_errors() as exc:
                _warn(f"{len(self._pending)} logged steps never reached MLflow (they are in {self.metrics_path})", exc)
        try:
            self._retry(self._client.set_terminated, self.run_id, status)
        except _transient_errors() as exc:
            _warn(f"could not set run {self.run_id} to {status}", exc)

    def __enter__(self) -> RunTracker:
        if self.run_id is None:
            self.start()
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            status = "FINISHED"
        elif issubclass(exc_type, Exception):
            status = "FAILED"
        else:  # KeyboardInterrupt, SystemExit: the run was stopped, not broken
            status = "KILLED"
        self.finish(status)
        return False

    # -- metrics -----------------------------------------------------------------------------------

    def log_metrics(self, metrics: Mapping[str, float], step: int) -> None:
        """Append to metrics.jsonl (durable), then send to MLflow; on failure keep the step pending."""
        record = {"step": int(step), "metrics": {k: float(v) for k, v in metrics.items()}, "time": time.time()}
        replayed = self._dropped.pop((record["step"], tuple(sorted(record["metrics"]))), None)
        if replayed is not None and replayed["metrics"] == record["metrics"]:
            # A resumed run re-logging a value MLflow already holds: the same timestamp makes it an exact
            # duplicate, which MLflow drops, so the MLflow history equals an uninterrupted run's.
            record["time"] = replayed["time"]
        with open(self.metrics_path, "a") as f:
            f.write(json.dumps(record) + "\n")
            f.flush()
            os.fsync(f.fileno())

        if self._pending:
            # Mid-outage: one attempt per call, so a dead server does not stall every training step.
            self._pending.add(record["step"])
            records, retries = self._pending_records(), 0
        else:
            records, retries = [record], self.retries
        try:
            self._retry(self._send, records, retries=retries)
        except _transient_errors() as exc:
            if not self._pending:
                _warn(f"MLflow metric logging failed, will replay from {self.metrics_path}", exc)
            self._pending.add(record["step"])
            return
        self._pending.clear()

    def log_running_score(self, step: int) -> None:
        """Log score/success_mean and score/success_final_mean at `step` (see `running_scores`), from
        metrics.jsonl, so a resumed run counts the evaluations before its interruption too."""
        scores = running_scores(self.metrics_history(), step)
        if scores:
            self.log_metrics(scores, step)

    def _pending_records(self) -> list[dict]:
        # Re-sending an already stored value of the same step is harmless: MLflow drops exact duplicates
        # (same key, value, step and timestamp, and the timestamp comes from the file).
        return [r for r in self.metrics_history() if r["step"] in self._pending]

    def _send(self, records: Sequence[dict]) -> None:
        # mlflow is imported only when a run is tracked
        from mlflow.entities import Metric

        metrics = [
            Metric(key, value, int(r["time"] * 1000), r["step"]) for r in records for key, value in r["metrics"].items()
        ]
        for chunk in _chunks(metrics, MAX_METRICS_PER_BATCH):
            self._client.log_batch(self.run_id, metrics=chunk)

    def metrics_history(self) -> list[dict]:
        """All records of metrics.jsonl in order; a torn last line (killed mid-write) is ignored."""
        return read_metrics(self.run_dir)

    def truncate_history(self, last_step: int) -> None:
        """Keep records with step <= last_step, so a run resumed from an older checkpoint logs like an
        uninterrupted one. MLflow keeps what it already received; re-logging the same values later reuses
        their timestamps (see log_metrics), so MLflow does not get them twice."""
        history = self.metrics_history()
        kept = [r for r in history if r["step"] <= last_step]
        self._dropped = {(r["step"], tuple(sorted(r["metrics"]))): r for r in history if r["step"] > last_step}
        tmp = self.metrics_path.with_suffix(".jsonl.tmp")
        with open(tmp, "w") as f:
            f.writelines(json.dumps(r) + "\n" for r in kept)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.metrics_path)
        self._pending = {s for s in self._pending if s <= last_step}

    def _drop_torn_tail(self) -> None:
        """Cut a partial last line left by a kill, so the next append does not glue onto it."""
        if not self.metrics_path.exists():
            return
        data = self.metrics_path.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.metrics_path, "r+b") as f:
                f.truncate(data.rfind(b"\n") + 1)

    # -- tags and artifacts ------------------------------------------------------------------------

    def set_tags(self, tags: Mapping[str, object]) -> bool:
        """Tags learnt after start, such as where a resumed run picked up; returns False (after a
        warning) if MLflow keeps failing: a tag is not worth a training run."""
        try:
            self._log_batch(tags={key: str(value) for key, value in tags.items()})
        except _transient_errors() as exc:
            _warn(f"could not set tags {sorted(tags)}", exc)
            return False
        return True

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> bool:
        """Upload a file; returns False (after a warning) if MLflow keeps failing."""
        try:
            self._retry(self._client.log_artifact, self.run_id, str(path), artifact_path)
        except _transient_errors() as exc:
            _warn(f"could not log artifact {path}", exc)
            return False
        return True

    def log_policy(self, policy, input_width: int, name: str = "final_agent") -> str | None:
        """The trained policy as an MLflow model (`mlflow.pytorch.load_model(uri)` opens it): a module from the
        observation and goal, concatenated, [B, input_width], to the plan of actions [B, n, A], exported with
        torch.export (no pickled code) and its signature taken from an input example. Returns the model's URI,
        or None (after a warning) if it could not be logged: the policy is in final_agent.pt anyway."""
        mlflow = _import_mlflow()
        example = np.zeros((2, input_width), dtype=np.float32)  # two rows: the batch dimension stays free
        try:
            mlflow.set_experiment(experiment_id=self.experiment_id)  # where the logged model is listed
            info = mlflow.pytorch.log_model(
                copy.deepcopy(policy).cpu().float().eval(),
                name=name,
                input_example=example,
                run_id=self.run_id,
                serialization_format="pt2",
                # what MLflow would infer in a subprocess, seconds per run
                pip_requirements=[f"torch=={metadata.version('torch')}"],
            )
        except Exception as exc:  # logging never costs a trained run; final_agent.pt holds the policy
            _warn(f"could not log the policy as an MLflow model {name}", exc)
            return None
        return info.model_uri

    def log_figure_learning_curve(
        self, x_key: str, panels: str | Sequence[str | Sequence[str]], path: str | Path, x_label: str | None = None
    ) -> Path:
        """PNG of metrics.jsonl's metrics against x_key ("step" or any metric), saved to path and logged.

        `panels`: one key, or one entry per stacked panel, each a key or the keys that share that panel's axes.
        """
        # matplotlib only when a figure is drawn
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        panels = [
            [panel] if isinstance(panel, str) else list(panel)
            for panel in ([panels] if isinstance(panels, str) else panels)
        ]
        history = self.metrics_history()
        figure = Figure(figsize=(7, 1.5 + 2.5 * len(panels)), layout="constrained")
        FigureCanvasAgg(figure)  # Agg without pyplot: no global backend switch, no GUI
        all_axes = figure.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        for axes, y_keys in zip(all_axes, panels):
            for y_key in y_keys:
                points = [
                    (r["step"] if x_key == "step" else r["metrics"][x_key], r["metrics"][y_key])
                    for r in history
                    if y_key in r["metrics"] and (x_key == "step" or x_key in r["metrics"])
                ]
                if points:
                    axes.plot(*zip(*points), label=y_key)
            axes.grid(alpha=0.3)
            if axes.lines:
                axes.legend()
        all_axes[-1].set_xlabel(x_label or x_key)
        all_axes[0].set_title(self.run_name, fontsize=9)
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        figure.savefig(path, dpi=100)
        self.log_artifact(path)
        return path

    # -- retries -----------------------------------------------------------------------------------

    def _retry(self, fn: Callable, *args, retries: int | None = None, **kwargs):
        retries = self.retries if retries is None else retries
        for attempt in range(retries + 1):
            try:
                return fn(*args, **kwargs)
            except _transient_errors():
                if attempt == retries:
                    raise
                time.sleep(self.backoff_s * 2**attempt)


def log_sweep_report(
    tracking_uri: str, sweep_name: str, out_dir: Path, files: dict[str, Path], tags: dict
) -> RunTracker:
    """A sweep's report files as artifacts of its MLflow run `sweep:<name>` (the parent of the sweep's runs, in
    the sweep's experiment); returns that run's tracker."""
    parent = RunTracker(
        tracking_uri, sweep_name, out_dir.parent / "_sweep", f"sweep:{sweep_name}", sweep_name, tags, {}
    )
    parent.start()
    for path in files.values():
        parent.log_artifact(path, "report")
    parent.finish()
    return parent
