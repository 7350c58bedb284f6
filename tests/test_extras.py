"""The extras install what their users need (pyproject's lists against what is imported)."""

from __future__ import annotations

import ast
import json
import re
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
#: stiffkit subpackages whose optional packages come with an extra
SUBPACKAGE_EXTRA = {"viz": "viz", "design": "design", "maps": "maps"}


def _name(req: str) -> str:
    return re.split(r"[\s\[<>=!~;]", req.strip(), maxsplit=1)[0].lower().replace("_", "-")


def _requirements(extra: str | None) -> set[str]:
    """Distribution names an extra installs (None: the core), self-references followed."""
    reqs = PROJECT["dependencies"] if extra is None else PROJECT["optional-dependencies"][extra]
    out = set()
    for r in reqs:
        if _name(r) == "stiffkit":
            for e in re.search(r"\[(.*?)\]", r).group(1).split(","):
                out |= _requirements(e.strip())
        else:
            out.add(_name(r))
    return out


def _imports(notebook: Path) -> set[str]:
    mods = set()
    for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]:
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"])
        src = "\n".join(s for s in src.splitlines() if not s.lstrip().startswith(("%", "!")))
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.Import):
                mods |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module:
                mods.add(node.module)
    return mods


def test_viz_extra_can_take_screenshots():
    """`stiffkit view --screenshot` drives Chromium over websocket-client: in [viz]."""
    assert "websocket-client" in _requirements("viz")
    assert {"meshcat", "pillow"} <= _requirements("viz")


@pytest.mark.parametrize("notebook", sorted((ROOT / "notebooks").glob("*.ipynb")),
                         ids=lambda p: p.stem)
def test_notebooks_extra_covers_every_notebook(notebook):
    """Every package a notebook imports — directly, or through the stiffkit subpackage it uses
    (stiffkit.design needs pymoo, stiffkit.viz meshcat) — comes with [notebooks]."""
    have = _requirements("notebooks") | _requirements(None)
    dists = packages_distributions()
    for mod in _imports(notebook):
        top, *rest = mod.split(".")
        if top == "stiffkit":
            extra = SUBPACKAGE_EXTRA.get(rest[0]) if rest else None
            if extra is not None:
                missing = _requirements(extra) - have
                assert not missing, f"{notebook.stem} uses {mod}: [notebooks] lacks {missing}"
            continue
        if top in sys.stdlib_module_names:
            continue
        names = {d.lower().replace("_", "-") for d in dists.get(top, [top])}
        assert names & have, f"{notebook.stem} imports {top}: [notebooks] lacks {names}"
