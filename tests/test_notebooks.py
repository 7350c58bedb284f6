"""Every notebook in notebooks/ executes without error, and every number its prose states is
one its code prints (so the docs cannot drift).

The prose check (``tests/prose_numbers.py``): each number in a markdown cell must be printed by
a code cell of the same run (stream output or a result's text), be a literal in a code cell
(an input the notebook states in code), or be declared in the notebook's ``QUOTED`` (numbers
quoted from elsewhere — a paper's inputs, a unit conversion — with the reason; written into the
notebook's metadata by ``tools/make_notebooks.py``). A notebook that prints the number a
sentence states, in the sentence's own rounding, cannot say one thing and compute another.
"""

from __future__ import annotations

import functools
from pathlib import Path

import prose_numbers
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


@functools.cache
def _executed(path: Path):
    """The notebook at ``path`` after a fresh run (in a temporary folder), run once per session."""
    import tempfile

    nbformat = pytest.importorskip("nbformat", reason="install stiffkit[notebooks]")
    nbclient = pytest.importorskip("nbclient", reason="install stiffkit[notebooks]")
    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                         resources={"metadata": {"path": tmp}})
        client.execute()
    return nb


def _evidence(nb) -> str:
    """The code cells' sources and their printed outputs of a run."""
    parts = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        parts.append(cell.source)
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream":
                parts.append(out.get("text", ""))
            elif "data" in out:
                parts.append(out["data"].get("text/plain", ""))
    return "\n".join(parts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path):
    nb = _executed(path)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors


#: notebooks whose prose numbers are known not to be printed yet, with who fixes them: strict
#: xfail, so the entry must go as soon as the notebook complies (the test then XPASSes and fails)
NOT_YET_ASSERTED: dict[str, str] = {}


def _prose_marks(path):
    why = NOT_YET_ASSERTED.get(path.stem)
    return [pytest.mark.xfail(strict=True, reason=why)] if why else []


@pytest.mark.parametrize("path", [pytest.param(p, marks=_prose_marks(p)) for p in NOTEBOOKS],
                         ids=[p.stem for p in NOTEBOOKS])
def test_notebook_prose_numbers_are_computed(path):
    """Each number of the notebook's markdown is printed by this run of its code, written in its
    code, or declared quoted (with a reason) in its metadata."""
    nb = _executed(path)
    quoted = nb.metadata.get("stiffkit", {}).get("quoted", {})
    prose = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    missing = prose_numbers.missing(prose, _evidence(nb), quoted=quoted)
    assert not missing, (
        f"{path.name}: numbers in the prose that no code cell prints (in the prose's rounding) "
        f"and that are not declared in QUOTED of tools/notebook_sources/{path.stem}.py: "
        f"{missing}")


def test_prose_number_check_can_fail():
    """The check itself: a stated number that the output does not hold is reported, in the
    prose's rounding; quoted numbers, code spans and references are not."""
    prose = "about 3.38 times (Table 5, eq. 57, `q0 = 12`), 1,000,000 samples, 3×10⁻⁷, 58x, 16 %"
    assert prose_numbers.missing(prose, "ratio 3.381; 1000000; 3e-07; 58.0; 16.0") == ["3.38"]
    assert prose_numbers.missing(prose, "3.380 1e6 3e-7 58 16") == []
    assert prose_numbers.missing(prose, "3.38 3e-07 58 16", quoted={"1,000,000": "n"}) == []
