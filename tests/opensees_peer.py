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

#: The start of a peer script: read the JSON model, 3D model with six DOFs per node, ``nodes``.
NODES = r"""
import json, sys
import openseespy.opensees as ops

m = json.load(sys.stdin)
ops.wipe()
ops.model("basic", "-ndm", 3, "-ndf", 6)
for i, xyz in enumerate(m["nodes"]):
    ops.node(i, *xyz)
"""

#: Frame elements of ``elements``: ``ElasticTimoshenkoBeam`` where shear areas ``Avy``, ``Avz``
#: are given, else ``elasticBeamColumn``; local x-z plane from ``vecxz``.
ELEMENTS = r"""
for e, el in enumerate(m["elements"]):
    ops.geomTransf("Linear", e, *el["vecxz"])
    if "Avy" in el:
        ops.element("ElasticTimoshenkoBeam", e, el["a"], el["b"], el["E"], el["G"], el["A"],
                    el["J"], el["Iy"], el["Iz"], el["Avy"], el["Avz"], e)
    else:
        ops.element("elasticBeamColumn", e, el["a"], el["b"], el["A"], el["E"], el["G"],
                    el["J"], el["Iy"], el["Iz"], e)
"""


#: A linear static analysis: exact constraints (Transformation handler), UmfPack.
STATIC = r"""
ops.constraints("Transformation")
ops.numberer("RCM")
ops.system("UmfPack")
ops.algorithm("Linear")
ops.integrator("LoadControl", 1.0)
ops.analysis("Static")
"""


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
