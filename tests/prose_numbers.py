"""Numbers in prose, and whether the text that is supposed to produce them contains them.

Used by ``tests/test_notebooks.py`` (every number in a notebook's markdown must be printed by
its code cells, be a literal in its code, or be declared quoted) and by
``tests/test_benchmarks.py`` (every number in the README's Benchmarks section must be in the
benchmark's stored report). A prose number matches when the same value is printed: "3.38" is
matched by "3.38" or "3.380" (not by "3.381" or "3.4"), "1,000,000" by "1000000", "16 %" by
"+16.0 %", "3×10⁻⁷" by "3e-07", "10^5" by "100000". Signs are ignored.

Skipped in prose: inline code spans (identifiers, commands), section, equation, table and
figure references ("§3.2", "eq. 57", "Fig. 8", "Table 5", an equation number in
parentheses "(36)", "(34, 38–39)"), LaTeX subscripts ("$J_{l,11}$"), years in citations ("et al.
(2016)", "(2013, ..."), markdown link targets, names ("link 3", "node 4", "leg 1", "joint 2",
"pair 2"), and digits that belong to a word or a symbol
("2R", "R-2000iC", "x50", "ur5", "$k_1$", "$a^3$"). A trailing "x" ("58x", a ratio) does not
make a number part of a word.
"""

from __future__ import annotations

import re

_SUP = "⁰¹²³⁴⁵⁶⁷⁸⁹"
_TO_ASCII = str.maketrans(_SUP + "⁻⁺−", "0123456789-+-")


def _exp(exp: str, sup: str) -> str:
    """A power of ten's exponent: "^11", "^{-4}" or superscript "⁻⁴"."""
    return rf"(?:\^\{{?(?P<{exp}>[-+−]?\d+)\}}?|(?P<{sup}>[⁻⁺]?[{_SUP}]+))"


_NUMBER = re.compile(
    "(?P<bare>10" + _exp("bexp", "bsup") + ")"  # "10⁻⁴", "10^{11}"
    r"|(?P<mant>\d{1,3}(?:,\d{3})+(?!\d)|\d+)(?P<frac>\.\d+)?(?:[eE](?P<e>[-+−]?\d+))?"
    r"(?P<pow>\s*(?:×|\\times|·|\\cdot)\s*10" + _exp("exp", "sup") + ")?"
)
_SKIP = [
    re.compile(r"`[^`]*`"),  # inline code
    re.compile(r"(?:§|\beqs?\.|\bEqs?\.|\bFigs?\.|\bTables?|\bSection|\bref\.)\s*\(?\d+(?:\.\d+)*"
               r"(?:\(\w\))?"),
    re.compile(r"et al\.?,?\s*\(?\d{4}"),
    re.compile(r"\((?:19|20)\d{2}(?=[,;)])"),
    re.compile(r"\]\([^)]*\)"),  # markdown link targets
    re.compile(r"\b(?:[Ll]ink|[Nn]ode|[Ll]eg|[Jj]oint|[Pp]air) \d+\b"),  # names: "link 3"
    re.compile(r"\(\d+(?:\s*[,–-]\s*\d+)*\)"),  # equation references: "(36)", "(34, 38–39)"
    re.compile(r"_\{[^}]*\}"),  # LaTeX subscripts are indices: "$J_{l,11}$"
]


def _int(text: str) -> int:
    return int(text.translate(_TO_ASCII))


def _value(m: re.Match) -> float:
    if m.group("bare"):
        return float(f"1e{_int(m.group('bexp') or m.group('bsup'))}")
    exponent = _int(m.group("e") or "0")
    if m.group("pow"):
        exponent += _int(m.group("exp") or m.group("sup"))
    return float(f"{m.group('mant').replace(',', '')}{m.group('frac') or ''}e{exponent}")


def numbers(text: str, *, prose: bool = True) -> list[tuple[str, float]]:
    """(text, value) of every number in ``text``. ``prose=True`` applies the skips above;
    ``prose=False`` (printed output, code) also takes numbers with a unit or letter glued on
    ("0.52x", "7.9us", "1e-07")."""
    if prose:
        for pattern in _SKIP:
            text = pattern.sub(lambda m: " " * len(m.group(0)), text)
    out = []
    for m in _NUMBER.finditer(text):
        a, b = m.span()
        before = text[a - 1] if a else " "
        after = text[b] if b < len(text) else " "
        if before.isalnum() or before in "_^{\\" or before == "." and text[a - 2 : a - 1].isdigit():
            continue  # part of an identifier or symbol, or the tail of a number
        if prose and after.isalpha() and not (after == "x" and not text[b + 1 : b + 2].isalnum()):
            continue  # "2R", "6th", "5e" — but "58x" is a ratio
        if prose and after == "_":
            continue
        out.append((m.group(0), _value(m)))
    return out


def values(text: str) -> set[float]:
    """The absolute values of every number in ``text`` (output, code)."""
    return {abs(v) for _, v in numbers(text, prose=False)}


def missing(prose: str, evidence: str, *, quoted=()) -> list[str]:
    """The numbers of ``prose`` whose value is neither in ``evidence`` nor in ``quoted`` (the
    texts of numbers the prose quotes from elsewhere, e.g. a paper's inputs), in order."""
    have = values(evidence) | {abs(v) for q in quoted for _, v in numbers(str(q), prose=False)}
    out: list[str] = []
    for text, v in numbers(prose):
        if abs(v) not in have and text not in out:
            out.append(text)
    return out
