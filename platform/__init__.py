"""The experiment platform (CLI, run lifecycle, tracking) - and, at the same time, Python's `platform`.

This package shadows the standard-library module `platform` whenever the repository root is on
`sys.path` (`python -m platform`, pytest from the root, submitit jobs started there). torch, numpy and
mlflow all `import platform`, so this file loads the real stdlib module from its file and re-exports
its whole public and private API: `platform.system()`, `platform.uname()`, ... return exactly what the
stdlib returns, because they *are* the stdlib functions (with their own module globals and caches).
"""

import importlib.util as _importlib_util
import sys as _sys
import sysconfig as _sysconfig
from pathlib import Path as _Path


def _load_stdlib_platform():
    path = _Path(_sysconfig.get_paths()["stdlib"]) / "platform.py"
    spec = _importlib_util.spec_from_file_location("_stdlib_platform", path)
    module = _importlib_util.module_from_spec(spec)
    _sys.modules["_stdlib_platform"] = module
    spec.loader.exec_module(module)
    return module


_stdlib_platform = _sys.modules.get("_stdlib_platform") or _load_stdlib_platform()
globals().update(
    {
        name: value
        for name, value in vars(_stdlib_platform).items()
        if not (name.startswith("__") and name.endswith("__"))
    }
)


def __getattr__(name):
    return getattr(_stdlib_platform, name)
