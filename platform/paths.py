"""Where the repository's parts lie, for every module that reads them (the console command finds them from
any working directory through these)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = str(ROOT / "conf")  # Hydra's config groups; a str, as Hydra's config_path takes it
SWEEPS_DIR = ROOT / "sweeps"
FINISHED = "finished.json"  # a run's summary, written last: its run directory holds a finished run


def run_dir(cfg, key: str) -> Path:
    """A run's directory, in every family: `<output_dir>/<tracking.experiment>/<run key>`."""
    return Path(cfg.output_dir).resolve() / cfg.tracking.experiment / key
