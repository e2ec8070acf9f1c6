"""`python -m platform.worker RUN.yaml TAGS.json`: one run of a sweep in its own process.

The launcher writes each run's resolved config, so a worker trains exactly what the sweep expanded, without
composing it again. It runs from the repository root, where `platform` is this package.
"""
import json
import sys
from pathlib import Path

from omegaconf import OmegaConf

from platform.run import run

if __name__ == "__main__":
    config_file, tags_file = map(Path, sys.argv[1:3])
    run(OmegaConf.load(config_file), extra_tags=json.loads(tags_file.read_text()))
