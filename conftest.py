"""Repository-root conftest: make `platform` mean this repository's package inside the pytest process.

pytest imports the standard-library `platform` before it reads this file, so `import platform.train`
would fail with "platform is not a package". The package re-exports the stdlib API (see
platform/__init__.py), so modules that already hold the stdlib module keep working after the swap.
"""

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede any dm_control import

ROOT = str(Path(__file__).resolve().parent)
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
if not hasattr(sys.modules.get("platform"), "__path__"):
    sys.modules.pop("platform", None)
    import platform  # noqa: E402,F401  (this repository's package now)
