r"""Compliance budget: which joint, bearing or link segment makes the tip soft.

The Cartesian compliance is a sum of per-element terms (joints: :math:`c_i J_i J_i^T`; bearings
and link segments: :math:`X_e C_e X_e^T`), so each element's share is exact, not a sensitivity:

- ``translation_share``: its part of :math:`\mathrm{tr}\,C_{tt}` (mean translational compliance
  [m/N]) — how much of the tip's softness against forces it causes;
- ``rotation_share``: its part of :math:`\mathrm{tr}\,C_{rr}` [rad/(N·m)];
- under a wrench ``w``: its displacement :math:`\delta x_e = C_e w` [m, rad] (they add up to
  the deflection) and its ``energy_share`` :math:`w^T C_e w / w^T C w` (non-negative, sums to 1);
- under self-weight (a :class:`~stiffkit.results.Deflection` with ``gravity``, with or without a
  wrench): its part :math:`\delta x_e` of the printed deflection, each element carrying the
  loads beyond it (:func:`stiffkit.stiffness.deflection_parts`); the energy share is then not
  defined (the loads act all along the arm, not only at the frame);
- under any load: ``displacement_share`` :math:`\delta p_e \cdot \delta p / |\delta p|^2`, its
  part of the frame's translation along that translation (sums to 1; negative where an element
  moves the frame back).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InputError
from .results import CartesianStiffness, Deflection

__all__ = ["BudgetEntry", "ComplianceBudget", "compliance_budget"]


@dataclass(frozen=True)
class BudgetEntry:
    """One element's share. Shares are fractions [-]; ``deflection`` is [m, m, m, rad, rad, rad]
    in the result's reference frame (None without a load); ``energy_share`` is None without a
    wrench or with self-weight, ``displacement_share`` None without a load."""

    name: str
    kind: str
    translation_share: float
    rotation_share: float
    energy_share: float | None
    deflection: np.ndarray | None
    displacement_share: float | None = None


@dataclass(frozen=True)
class ComplianceBudget:
    """Shares of every compliant element in a result, largest translational share first."""

    entries: tuple[BudgetEntry, ...]
    frame: str
    reference_frame: str
    method: str
    wrench: np.ndarray | None
    gravity: str | None = None

    @property
    def loaded(self) -> bool:
        """Whether the entries carry deflections (a wrench or self-weight)."""
        return self.wrench is not None or self.gravity is not None

    def table(self) -> str:
        """A readable table (shares in %, deflections in mm and mrad)."""
        head = f"{'element':<34}{'C_tt %':>8}{'C_rr %':>8}"
        if self.loaded:
            head += f"{'energy %':>10}{'δp %':>8}{'|δp| mm':>10}{'|δφ| mrad':>11}"
        load = ""
        if self.gravity is not None:
            load = f", under self-weight ({self.gravity})" + (
                " and the wrench" if self.wrench is not None and np.any(self.wrench) else "")
        elif self.wrench is not None:
            load = ", under the wrench"
        lines = [f"compliance budget at {self.frame!r} ({self.reference_frame}, method "
                 f"{self.method}{load}); δp %: part of the frame's translation along it", head]
        for e in self.entries:
            row = f"{e.name:<34}{100 * e.translation_share:>8.2f}{100 * e.rotation_share:>8.2f}"
            if self.loaded:
                dp = 1e3 * np.linalg.norm(e.deflection[:3])
                dphi = 1e3 * np.linalg.norm(e.deflection[3:])
                energy = "—" if e.energy_share is None else f"{100 * e.energy_share:.2f}"
                row += (f"{energy:>10}{100 * e.displacement_share:>8.2f}{dp:>10.4g}"
                        f"{dphi:>11.4g}")
            lines.append(row)
        return "\n".join(lines)

    def to_dict(self) -> list[dict[str, Any]]:
        return [
            {"name": e.name, "kind": e.kind, "translation_share": e.translation_share,
             "rotation_share": e.rotation_share, "energy_share": e.energy_share,
             "displacement_share": e.displacement_share,
             "deflection": None if e.deflection is None else e.deflection.tolist()}
            for e in self.entries
        ]


def _terms(result: CartesianStiffness) -> list[tuple[str, str, np.ndarray]]:
    J = result.details["jacobian"]
    c = result.details["joint_compliance"]
    names = result.details.get("joint_names") or [f"joint {i}" for i in range(len(c))]
    out = [(f"joint {n}", "joint", c[i] * np.outer(J[:, i], J[:, i]))
           for i, n in enumerate(names) if c[i] > 0.0]
    for name, Ce in result.details.get("elements", {}).items():
        out.append((name, name.split(" ", 1)[0], Ce))
    return out


def compliance_budget(result: CartesianStiffness | Deflection, wrench=None) -> ComplianceBudget:
    """Budget of a result (from ``cartesian_stiffness`` or ``deflection``).

    Parameters
    ----------
    result : CartesianStiffness or Deflection
        A Deflection brings its own wrench and self-weight: the entries' deflections then add
        up to ``result.displacement``.
    wrench : array-like (6,), optional
        ``[f; m]`` [N, N·m] at the result frame in its reference frame, for the deflection
        shares (replaces a Deflection's wrench; not with self-weight).
    """
    from .state import as_wrench

    gravity = None
    parts = None
    if isinstance(result, Deflection):
        gravity = result.gravity
        if gravity is not None:
            if wrench is not None:
                raise InputError("a deflection under self-weight has its own loads: give no "
                                 "wrench= to its budget")
            from .stiffness import deflection_parts

            parts = deflection_parts(result)
        w = result.wrench if wrench is None else as_wrench(wrench)
        result = result.result
    else:
        w = None if wrench is None else as_wrench(wrench)
    if result.method not in ("joints", "vjm"):
        raise InputError(
            f"the compliance budget is a sum over joints and elements: use method 'joints' or "
            f"'vjm', not {result.method!r}"
        )
    terms = _terms(result)
    if parts is None and w is not None:
        parts = {name: Ce @ w for name, _, Ce in terms}
    C = result.compliance
    tt, rr = np.trace(C[:3, :3]), np.trace(C[3:, 3:])
    energy = None if w is None or gravity is not None else float(w @ C @ w)
    total = None if parts is None else sum(parts.values(), np.zeros(6))
    p2 = None if total is None else float(total[:3] @ total[:3])
    known = {name for name, _, _ in terms}
    extra = [(n, n.split(" ", 1)[0], None) for n in (parts or {}) if n not in known]
    entries = []
    for name, kind, Ce in terms + extra:
        dx = None if parts is None else np.array(parts.get(name, np.zeros(6)), dtype=float)
        if dx is not None:
            dx.setflags(write=False)
        entries.append(BudgetEntry(
            name, kind,
            float(np.trace(Ce[:3, :3]) / tt) if Ce is not None and tt > 0 else 0.0,
            float(np.trace(Ce[3:, 3:]) / rr) if Ce is not None and rr > 0 else 0.0,
            None if energy is None else (float(w @ Ce @ w) / energy if energy > 0 else 0.0),
            dx,
            None if dx is None else (float(dx[:3] @ total[:3]) / p2 if p2 > 0 else 0.0),
        ))
    entries.sort(key=lambda e: -e.translation_share)
    return ComplianceBudget(tuple(entries), result.frame, result.reference_frame, result.method,
                            w, gravity)
