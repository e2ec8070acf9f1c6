"""The `platform` package must keep the standard library's `platform` API intact (see platform/__init__.py)."""

import json
import subprocess
import sys

import pytest

from conftest import ROOT, platform_command

# Runs in a fresh interpreter from the repository root, so `import platform` finds this package first,
# then compares every listed function with the stdlib module loaded from its own file.
PROBE = r"""
import json, sys, sysconfig, importlib.util
sys.path.insert(0, sys.argv[1])
import numpy, torch, mlflow, optuna  # each of these imports `platform` itself
import platform
spec = importlib.util.spec_from_file_location("reference_platform", sysconfig.get_paths()["stdlib"] + "/platform.py")
reference = importlib.util.module_from_spec(spec); spec.loader.exec_module(reference)
names = ["system", "machine", "node", "release", "version", "processor", "python_version",
         "python_version_tuple", "python_implementation", "python_compiler", "python_build",
         "architecture", "platform", "libc_ver", "uname", "freedesktop_os_release"]
same = {n: repr(getattr(platform, n)()) == repr(getattr(reference, n)()) for n in names}
print(json.dumps({"same": same, "is_package": hasattr(platform, "__path__"),
                  "file": platform.__file__, "torch_sees": torch.__version__,
                  "uname_fields": [list(platform.uname()._fields), list(reference.uname()._fields)]}))
"""


def test_stdlib_platform_api_survives_with_torch_numpy_mlflow_optuna_imported():
    out = subprocess.run([sys.executable, "-c", PROBE, str(ROOT)], cwd=ROOT, capture_output=True, text=True, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["is_package"], "the repository's platform package was not the one imported"
    assert result["file"].startswith(str(ROOT))
    assert all(result["same"].values()), {k: v for k, v in result["same"].items() if not v}
    ours, stdlib = result["uname_fields"]
    assert ours == stdlib and ours[:5] == ["system", "node", "release", "version", "machine"]


@pytest.mark.e2e
def test_python_dash_m_platform_is_the_cli():
    out = subprocess.run(platform_command("--help"), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage") and "python -m platform plan sweep=NAME" in out.stdout
    assert "run groups (GROUP=CHOICE):" in out.stdout and "agent " in out.stdout  # --help adds the groups
