"""What ``stiffkit info`` says about a spec's uncertainty (text lines and a JSON part)."""

from __future__ import annotations

import numpy as np

from ..robot import Robot
from .spec_section import parameter_kind

__all__ = ["uncertainty_info", "uncertainty_lines"]


def uncertainty_info(robot: Robot) -> dict | None:
    """The spec's uncertainty as JSON (None when it gives none): per parameter its std, and
    for joints the std of the stiffness ``σ_k = σ_c / c²`` and its relative size."""
    spec = robot.spec
    u = None if spec is None else spec.uncertainty
    if u is None:
        return None
    params = []
    for name, s in zip(u.parameters, u.std, strict=True):
        kind, owner = parameter_kind(name)
        entry = {"name": name, "std": float(s)}
        if kind == "joint":
            k = spec.joints[owner].stiffness
            unit = robot.joint(owner).stiffness_unit
            entry.update(stiffness=k, stiffness_std=float(s) * k**2, relative=float(s) * k,
                         units={"std": "m/N" if unit == "N/m" else "rad/(N·m)",
                                "stiffness_std": unit})
        else:
            entry.update(relative=float(s), units={"std": "-"})
        params.append(entry)
    return {"parameters": params, "noise_std": u.noise_std, "noise_relative": u.noise_relative,
            "noise_std_rotation": u.noise_std_rotation, "dof": u.dof, "source": u.source,
            "correlated": bool(np.any(np.abs(u.covariance - np.diag(np.diag(u.covariance)))
                                      > 0))}


def uncertainty_lines(robot: Robot) -> list[str]:
    """Readable lines for ``stiffkit info`` (none when the spec gives no uncertainty)."""
    info = uncertainty_info(robot)
    if info is None:
        return ["uncertainty: none (stiffkit identify -o writes it; or stiffness_std per joint)"]
    parts = []
    for p in info["parameters"]:
        if "stiffness_std" in p:
            parts.append(f"{p['name']} ±{p['stiffness_std']:.3g} {p['units']['stiffness_std']}"
                         f" ({100 * p['relative']:.3g} %)")
        else:
            parts.append(f"{p['name']} ×(1 ± {p['relative']:.3g})")
    lines = ["uncertainty (1 std" + (", correlated" if info["correlated"] else "") + "): "
             + ", ".join(parts)]
    extra = []
    if info["noise_std"] is not None:
        extra.append(f"measurement noise {info['noise_std'] * 1e3:.3g} mm per component"
                     + (f" + {info['noise_relative']:.3g}·|δp|" if info["noise_relative"]
                        else ""))
    if info["dof"] is not None:
        extra.append(f"{info['dof']} degrees of freedom")
    if info["source"]:
        extra.append(info["source"])
    if extra:
        lines.append("  " + "; ".join(extra))
    return lines
