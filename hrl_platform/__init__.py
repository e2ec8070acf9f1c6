"""`hrl-platform ...`: the console command installed with the package, the same as `python -m platform ...` run
in the repository root, but from any directory.

`python -m platform` outside the repository root runs Python's own `platform` module (the package shadows it only
where the repository is on sys.path). This command puts the repository first on sys.path, swaps a standard-library
`platform` imported at start-up for the package (which re-exports the whole stdlib API, see platform/__init__.py),
and runs the CLI; conf/ and sweeps/ are found next to the package, run directories and mlflow.db go to the
working directory as usual.
"""

import sys
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[1]


def main() -> None:
    if str(REPOSITORY) not in sys.path[:1]:
        sys.path.insert(0, str(REPOSITORY))
    if not hasattr(sys.modules.get("platform"), "__path__"):
        sys.modules.pop("platform", None)
    from platform.__main__ import main as cli_main

    cli_main()
