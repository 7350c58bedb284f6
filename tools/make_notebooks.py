"""Write the project's notebooks from cell sources (run: python tools/make_notebooks.py NAME).

Notebooks are generated so their code stays reviewable as plain Python; tests/test_notebooks.py
executes every notebook in notebooks/ so they cannot drift, and checks that every number in
their prose is printed by their code (or declared in the source's ``QUOTED`` dict, text ->
reason, for numbers quoted from elsewhere).
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]


def write(name: str, cells: list[tuple[str, str]], quoted: dict[str, str] | None = None) -> Path:
    """Execute ``cells`` and write ``notebooks/<name>.ipynb``. ``quoted``: numbers the prose
    quotes rather than computes (text -> why), kept in the notebook's metadata for
    tests/test_notebooks.py, which checks every other prose number against the outputs."""
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    if quoted:
        nb.metadata["stiffkit"] = {"quoted": dict(quoted)}
    for kind, src in cells:
        src = src.strip("\n")
        nb.cells.append(nbformat.v4.new_markdown_cell(src) if kind == "md"
                        else nbformat.v4.new_code_cell(src))
    path = ROOT / "notebooks" / f"{name}.ipynb"
    import nbclient  # store executed outputs so the notebook reads well without running it

    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT / "notebooks")}}).execute()
    nbformat.write(nb, path)
    return path


if __name__ == "__main__":
    import importlib

    for name in sys.argv[1:]:
        module = importlib.import_module(f"notebook_sources.{name}")
        print(write(name, module.CELLS, getattr(module, "QUOTED", None)))
