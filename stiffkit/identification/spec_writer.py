"""Write a stiffness spec (TOML, by hand) with identified values in place of the old ones.

The output is a copy of the robot's spec — materials, joints (with bearings), links, tip and
closures — where every identified joint stiffness replaces the spec's value. Link multipliers
``μ_l`` (``links=True``) become a material per link with ``E/μ_l`` and ``G/μ_l`` (a beam's
compliance is inversely proportional to E and G, Poisson's ratio is kept); a link given as a
6x6 matrix gets its compliance times ``μ_l`` (its stiffness divided by it); bearing multipliers
divide the bearing's ``tilt``, ``radial`` and ``axial`` stiffness. Values that were not
identified, or were estimated ``≤ 0``, keep the spec's value and say so in a comment.

The ``[uncertainty]`` section (:mod:`stiffkit.uncertainty.spec_section`) holds the covariance
of the identified parameters as they sit in the written spec: joint compliances ``c = 1/k`` as
fitted, and multipliers relative to the written values (``μ/μ̂``, nominal 1, so their
covariance is divided by ``μ̂`` on each side), with the noise the fit estimated and its degrees
of freedom. Parameters not identified are left out of it (the spec's value carries no stated
uncertainty) and named in a comment.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.materials import BUILTIN_MATERIALS, Material
from ..robot import Robot
from ..spec import LinkSpec
from .result import IdentificationResult

__all__ = ["identified_spec_toml", "uncertainty_table"]


def _key(name: str) -> str:
    if name and all(c.isalnum() or c in "_-" for c in name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")  # pragma: no cover - spec values only


def _usable(result: IdentificationResult, name: str) -> bool:
    i = result.parameter_names.index(name)
    v = result.estimate[i]
    return name not in result.unidentifiable and bool(np.isfinite(v)) and v > 0


def _joint_lines(robot: Robot, result: IdentificationResult) -> list[str]:
    spec = robot.spec
    lines: list[str] = []
    for j in robot.joints:
        old = spec.joints.get(j.name) if spec is not None else None
        k = result.joint_stiffness.get(j.name, np.nan)
        bearing = f"bearing {j.name}"
        mu = (result.estimate[result.parameter_names.index(bearing)]
              if bearing in result.parameter_names and _usable(result, bearing) else None)
        if np.isfinite(k):
            i = result.joint_names.index(j.name)
            lo, hi = result.stiffness_interval[i]
            note = (f"identified [{j.stiffness_unit}], {100 * result.confidence:g} % interval "
                    f"[{lo:.4g}, {hi:.4g}]")
            if old is not None:
                note += f"; was {old.stiffness:.6g}"
            values: dict = {"stiffness": float(k)}
        elif old is not None:
            why = result.unidentifiable.get(j.name, "compliance estimated ≤ 0")
            note, values = f"NOT identified ({why}); kept from the spec", {"stiffness":
                                                                           old.stiffness}
        else:
            lines += [f"# [joints.{_key(j.name)}] not identified "
                      f"({result.unidentifiable.get(j.name, 'compliance estimated ≤ 0')}); "
                      "add its stiffness", ""]
            continue
        if old is not None:
            for key in ("tilt", "radial", "axial"):
                value = getattr(old, key)
                if value is not None:
                    values[key] = value / mu if mu is not None else value
            for key in ("rotor_inertia", "gear_ratio"):  # inertia, not stiffness: as it was
                if getattr(old, key) is not None:
                    values[key] = getattr(old, key)
        lines.append(f"[joints.{_key(j.name)}]")
        lines += [f"{key} = {_value(v)}" + ("   # " + note if key == "stiffness" else "")
                  for key, v in values.items()]
        if mu is not None:
            lines.append(f"# bearing compliance multiplier identified: {mu:.6g}")
        lines.append("")
    return lines


def _link_material(link: LinkSpec, result: IdentificationResult) -> Material | None:
    name = f"link {link.name}"
    if name not in result.parameter_names or not _usable(result, name):
        return None
    mu = float(result.estimate[result.parameter_names.index(name)])
    mat = link.material
    return Material(f"{mat.name}_identified_{link.name}", mat.E / mu, mat.G / mu, mat.density)


def uncertainty_table(result: IdentificationResult, *, source: str | None = None
                      ) -> tuple[dict, list[str]]:
    """The ``[uncertainty]`` table of the written spec (module docstring) and the parameters
    left out of it."""
    keep = [i for i, n in enumerate(result.parameter_names) if _usable(result, n)]
    left = [n for n in result.parameter_names if not _usable(result, n)]
    n_joints = len(result.joint_names)
    scale = np.array([1.0 if i < n_joints else 1.0 / result.estimate[i] for i in keep])
    cov = np.asarray(result.covariance)[np.ix_(keep, keep)] * np.outer(scale, scale)
    table: dict = {"parameters": [result.parameter_names[i] for i in keep],
                   "covariance": (0.5 * (cov + cov.T)).tolist()}
    if np.isfinite(result.noise_std):
        table["noise_std"] = float(result.noise_std)
        if result.noise_relative > 0:
            table["noise_relative"] = float(result.noise_relative)
    if np.isfinite(result.noise_std_rotation):
        table["noise_std_rotation"] = float(result.noise_std_rotation)
    if result.dof > 0:
        table["dof"] = int(result.dof)
    table["source"] = (f"identified by stiffkit from {int(result.used.sum())} samples"
                       + (f" ({source})" if source else "") + f", frame {result.frame!r}, "
                       f"{result.components}, weighting {result.weighting}")
    return table, left


def _uncertainty_lines(result: IdentificationResult, source: str | None) -> list[str]:
    table, left = uncertainty_table(result, source=source)
    if not table["parameters"]:
        return ["# [uncertainty] not written: no parameter was identified", ""]
    lines = ["# Covariance of the identified parameters: joint compliances c = 1/k [rad/(N·m) "
             "or m/N],", "# multipliers [-] relative to this file (1 = as written).",
             "[uncertainty]"]
    lines.append(f"parameters = {_value(table.pop('parameters'))}")
    rows = table.pop("covariance")
    lines.append("covariance = [")
    lines += [f"  {_value(r)}," for r in rows]
    lines.append("]")
    units = {"noise_std": "   # m: std of one measured displacement component",
             "noise_relative": "   # -: noise std grows by this times |δp|",
             "noise_std_rotation": "   # rad", "dof": "   # residual degrees of freedom"}
    lines += [f"{k} = {_value(v)}{units.get(k, '')}" for k, v in table.items()]
    if left:
        lines.append(f"# no uncertainty for {', '.join(left)} (not identified)")
    lines.append("")
    return lines


def _matrix_table(link: LinkSpec, result: IdentificationResult) -> dict | None:
    name = f"matrix {link.name}"
    if link.matrix is None or name not in result.parameter_names or not _usable(result, name):
        return None
    mu = float(result.estimate[result.parameter_names.index(name)])
    table = link.matrix.to_dict()
    kind = link.matrix.kind
    table[kind] = (np.asarray(link.matrix.matrix) * (mu if kind == "compliance" else 1 / mu)
                   ).tolist()
    return table


def identified_spec_toml(robot: Robot, result: IdentificationResult, *,
                         source: str | None = None) -> str:
    """TOML text: the robot's spec with the identified values (see the module docstring).

    Parameters
    ----------
    robot : Robot
        The robot identified; its spec (if any) is copied.
    result : IdentificationResult
    source : str, optional
        Where the measurements came from, for the header comment.
    """
    spec = robot.spec
    head = [
        f"# Stiffness spec of {robot.name!r}: joint stiffness identified by stiffkit from "
        f"measured deflections{' (' + source + ')' if source else ''}.",
        f"# Copied from {spec.source or 'the robot spec in memory'}; identified values "
        "replace the joint stiffness." if spec is not None else "# No spec to copy from.",
        f"# Fit: frame {result.frame!r}, {result.components}, rank {result.rank} of "
        f"{result.n_parameters}, condition {result.condition:.4g}, residual RMS "
        f"{result.residual_rms * 1e3:.4g} mm, {int(result.used.sum())} of {result.used.size} "
        "samples. Units SI (N·m/rad, N/m, Pa, kg/m³, m).",
        "",
    ]
    links = dict(spec.links) if spec is not None else {}
    materials: dict[str, Material] = {}
    if spec is not None:
        materials = {n: m for n, m in spec.materials.items()
                     if n not in BUILTIN_MATERIALS or BUILTIN_MATERIALS[n] != m}
    link_materials = {}
    for name, link in links.items():
        mat = _link_material(link, result)
        if mat is not None:
            materials[mat.name] = mat
            link_materials[name] = mat.name
    lines = list(head)
    tip = spec.tip if spec is not None and spec.tip else result.frame
    lines += ["[tip]", f"frame = {_value(tip)}", ""]
    for name, mat in materials.items():
        lines += [f"[materials.{_key(name)}]", f"E = {_value(mat.E)}   # Pa",
                  f"G = {_value(mat.G)}   # Pa", f"density = {_value(mat.density)}   # kg/m³", ""]
    lines += _joint_lines(robot, result)
    for name, link in links.items():
        table = link.to_dict()
        matrix = _matrix_table(link, result)
        if matrix is not None:
            table["matrix"] = matrix
            mu = result.estimate[result.parameter_names.index(f"matrix {name}")]
            lines.append(f"# link compliance multiplier identified: {mu:.6g} (the matrix's "
                         "compliance times it)")
        if name in link_materials:
            table["material"] = link_materials[name]
            mu = result.estimate[result.parameter_names.index(f"link {name}")]
            lines.append(f"# link compliance multiplier identified: {mu:.6g} "
                         f"(material {link.material.name} with E and G divided by it)")
        lines.append(f"[links.{_key(name)}]")
        lines += [f"{k} = {_value(v)}" for k, v in table.items()]
        lines.append("")
    for closure in (spec.closures if spec is not None else ()):
        lines.append("[[closures]]")
        lines += [f"{k} = {_value(v)}" for k, v in closure.to_dict().items()]
        lines.append("")
    lines += _uncertainty_lines(result, source)
    if spec is not None and spec.damping is not None:
        lines.append("[damping]")
        lines += [f"{k} = {_value(v)}" for k, v in spec.damping.to_dict().items()]
        lines.append("")
    return "\n".join(lines)

