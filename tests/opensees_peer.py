"""Run an OpenSeesPy script in a subprocess (imported by the peer tests).

OpenSeesPy only imports with its bundled libraries on the loader path, so the script runs with
``LD_LIBRARY_PATH=<site-packages>/openseespylinux/lib``. It reads a JSON model from standard
input and prints one line ``RESULT<json>``; the test skips when openseespy is not installed
(the ``test`` extra has it).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest


def run_opensees(script: str, model) -> dict:
    """The JSON result of ``script`` run on ``model`` (a JSON-ready object)."""
    spec = importlib.util.find_spec("openseespylinux")
    if importlib.util.find_spec("openseespy") is None or spec is None:
        pytest.skip("openseespy is not installed (pip install openseespy) - peer check skipped")
    lib = Path(spec.submodule_search_locations[0]) / "lib"
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = f"{lib}{os.pathsep}{env.get('LD_LIBRARY_PATH', '')}"
    proc = subprocess.run(
        [sys.executable, "-c", script],
        input=json.dumps(model),
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT")]
    assert proc.returncode == 0 and lines, f"OpenSees failed:\n{proc.stdout}\n{proc.stderr}"
    return json.loads(lines[-1][len("RESULT") :])
