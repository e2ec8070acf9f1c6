"""Where the repository's parts lie, for every module that reads them (the console command finds them from
any working directory through these)."""

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = str(ROOT / "conf")  # Hydra's config groups; a str, as Hydra's config_path takes it
SWEEPS_DIR = ROOT / "sweeps"
FINISHED = "finished.json"  # a run's summary, written last: its run directory holds a finished run


def run_dir(cfg, key: str) -> Path:
    """A run's directory, in every family: `<output_dir>/<tracking.experiment>/<run key>`."""
    return Path(cfg.output_dir).resolve() / cfg.tracking.experiment / key


def write_whole(path: Path, text: str) -> None:
    """`text` as the file `path`, whole or not at all: written to a temporary name beside it (not *.json: a reader
    of the folder never sees a partial file), then renamed over it."""
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text)
    os.replace(temporary, path)
