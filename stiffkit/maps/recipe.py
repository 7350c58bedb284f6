"""What a worker process needs to rebuild a robot: its URDF text and its spec as a document.

A :class:`~stiffkit.Robot` holds a ``pinocchio.Model``, which is not meant to travel between
processes. Workers get a :class:`RobotRecipe` instead — the URDF text and the spec as the
TOML-shaped document :meth:`StiffnessSpec.from_dict` reads — and rebuild the robot with
:func:`stiffkit.load_robot`, once per process (:func:`robot_from_recipe` caches it by the
recipe's hash). The same document, serialised as canonical JSON, gives the spec hash recorded in
every map.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.materials import BUILTIN_MATERIALS
from ..robot import Robot
from ..spec import StiffnessSpec

__all__ = ["RobotRecipe", "spec_document", "robot_from_recipe"]

_CACHE: dict[str, Robot] = {}


def spec_document(spec: StiffnessSpec) -> dict[str, Any]:
    """The spec as the dict a TOML file parses to (``StiffnessSpec.from_dict`` reads it back).

    Materials that differ from the built-ins and every material a link uses are included.
    """
    materials = {}
    for name, m in spec.materials.items():
        if BUILTIN_MATERIALS.get(name) != m:
            materials[name] = {"E": m.E, "G": m.G, "density": m.density}
    for link in spec.links.values():
        m = link.material
        materials[m.name] = {"E": m.E, "G": m.G, "density": m.density}
    doc: dict[str, Any] = {}
    if materials:
        doc["materials"] = dict(sorted(materials.items()))
    if spec.joints:
        doc["joints"] = {n: j.to_dict() for n, j in sorted(spec.joints.items())}
    if spec.links:
        doc["links"] = {n: link.to_dict() for n, link in sorted(spec.links.items())}
    if spec.tip is not None:
        doc["tip"] = {"frame": spec.tip}
    if spec.closures:
        doc["closures"] = [c.to_dict() for c in spec.closures]
    if spec.uncertainty is not None:
        doc["uncertainty"] = spec.uncertainty.to_dict()
    if spec.damping is not None:
        doc["damping"] = spec.damping.to_dict()
    return doc


def _canonical(doc: Any) -> str:
    return json.dumps(doc, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True, eq=False)
class RobotRecipe:
    """A robot reduced to text that pickles: URDF XML plus the spec document.

    Attributes
    ----------
    name : str
        Robot name (for messages and map attributes).
    urdf : str
        URDF XML text (Pinocchio builds the same model from it as from the original file).
    spec_doc : dict or None
        :func:`spec_document` of the spec, None when the robot has none.
    spec_source : str or None
        Where the spec was read from.
    spec_text : str
        The spec file's text when it came from a file, else the canonical JSON of ``spec_doc``.
    spec_sha256 : str
        SHA-256 of the canonical JSON of ``spec_doc`` (comments and layout do not change it).
    urdf_sha256 : str
        SHA-256 of the URDF text.
    key : str
        SHA-256 of both: the per-process cache key.
    """

    name: str
    urdf: str
    spec_doc: dict | None
    spec_source: str | None
    spec_text: str = field(repr=False)
    spec_sha256: str
    urdf_sha256: str
    key: str

    @classmethod
    def from_robot(cls, robot: Robot) -> RobotRecipe:
        """The recipe of ``robot`` (and seed this process's cache with the robot itself)."""
        spec = robot.spec
        doc = None if spec is None else spec_document(spec)
        canonical = _canonical(doc)
        text = canonical
        if spec is not None and spec.source:
            try:
                text = Path(spec.source).read_text(encoding="utf-8")
            except OSError:
                pass
        urdf_sha = hashlib.sha256(robot.source.xml.encode("utf-8")).hexdigest()
        spec_sha = hashlib.sha256(canonical.encode("utf-8")).hexdigest()
        key = hashlib.sha256(f"{urdf_sha}:{spec_sha}".encode()).hexdigest()
        recipe = cls(robot.name, robot.source.xml, doc, spec.source if spec else None, text,
                     spec_sha, urdf_sha, key)
        _CACHE.setdefault(key, robot)
        return recipe

    def build(self) -> Robot:
        """A fresh robot from the recipe (:func:`stiffkit.load_robot` on the URDF text)."""
        from ..robot import load_robot

        spec = None
        if self.spec_doc is not None:
            spec = StiffnessSpec.from_dict(self.spec_doc, source=self.spec_source)
        return load_robot(self.urdf, spec=spec)


def robot_from_recipe(recipe: RobotRecipe) -> Robot:
    """The robot of ``recipe``, built once per process."""
    robot = _CACHE.get(recipe.key)
    if robot is None:
        robot = _CACHE[recipe.key] = recipe.build()
    return robot
