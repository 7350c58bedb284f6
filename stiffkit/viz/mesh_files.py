"""Which mesh files a drawing may read: the robot's own folders, never the rest of the disk.

A scene can be saved as a page and sent to someone (:meth:`Viewer.static_html`), so a URDF —
perhaps downloaded — must not pull arbitrary local files into it. A mesh URI is resolved as
:func:`stiffkit.robot.resolve_mesh` does (``package://``, ``file://``, relative to the URDF),
also searching the ROS package paths, and the file is used only if its real path (symbolic
links followed) lies inside one of the **mesh roots**:

- the URDF's folder;
- the package directories given to :func:`stiffkit.load_robot` (``package_dirs``);
- the ROS package paths: the entries of ``ROS_PACKAGE_PATH`` and ``<prefix>/share`` of every
  ``AMENT_PREFIX_PATH`` prefix;
- for example-robot-data models, example-robot-data's own folder (instead of the ``share``
  folder it is searched from).

Everything else — absolute paths, ``file://`` URIs, ``package://../../``, ``../`` out of the
URDF's folder, symbolic links that lead outside — is skipped with an
:class:`OutsideMeshWarning` naming the files, unless the caller opts in
(``allow_outside_meshes=True``, ``stiffkit view --allow-outside-meshes``). The files that are
read are parsed (by Pinocchio's mesh loader) and drawn as re-encoded triangles; their bytes
(comments, metadata, textures) never reach the scene.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

from ..robot import resolve_mesh

__all__ = ["OutsideMeshWarning", "MeshFile", "mesh_roots", "ros_package_dirs", "locate_mesh"]


class OutsideMeshWarning(UserWarning):
    """Mesh files outside the robot's folders were skipped (drawn as simple shapes)."""


@dataclass(frozen=True)
class MeshFile:
    """Where a mesh URI leads.

    Attributes
    ----------
    uri : str
        As written in the URDF.
    path : Path or None
        The real file (symbolic links resolved); None when it was not found.
    outside : str or None
        Why the file lies outside the mesh roots (None when inside, or not found).
    """

    uri: str
    path: Path | None
    outside: str | None = None


def ros_package_dirs() -> tuple[Path, ...]:
    """Existing ROS package folders: ``ROS_PACKAGE_PATH`` entries, ``AMENT_PREFIX_PATH``
    prefixes' ``share``."""
    dirs = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    dirs += [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
             if p]
    return tuple(d.resolve() for d in dirs if d.is_dir())


def _erd_folder(source) -> Path | None:
    if source.kind != "example-robot-data" or source.path is None:
        return None
    return next((p for p in source.path.parents if p.name == "example-robot-data"), None)


def mesh_roots(source) -> tuple[Path, ...]:
    """The folders whose files a drawing of ``source`` (a :class:`UrdfSource`) may read."""
    roots = [Path(d).resolve() for d in source.package_dirs]
    erd = _erd_folder(source)
    if erd is not None:  # its own folder, not the whole share folder it is found from
        roots = [d for d in roots if not (erd.is_relative_to(d) and d != erd)] + [erd]
    if source.path is not None:
        roots.append(source.path.parent.resolve())
    roots.extend(ros_package_dirs())
    return tuple(dict.fromkeys(roots))


def _why_outside(uri: str, found: Path) -> str:
    lexical = Path(os.path.normpath(found))
    if lexical != found.resolve() and any(p.is_symlink() for p in (lexical, *lexical.parents)):
        return "a symbolic link to a file outside"
    if uri.startswith("file://") or Path(uri).is_absolute():
        return "an absolute path"
    return "'..' leads out of the robot's folders"


def locate_mesh(uri: str, source, roots: tuple[Path, ...] | None = None) -> MeshFile:
    """Resolve ``uri`` (see the module docstring) and say whether it lies inside ``roots``
    (default :func:`mesh_roots`)."""
    roots = mesh_roots(source) if roots is None else roots
    search = dataclasses.replace(source, package_dirs=tuple(source.package_dirs)
                                 + ros_package_dirs())
    found = resolve_mesh(uri, search)
    if found is None:
        return MeshFile(uri, None)
    real = found.resolve()
    if any(real.is_relative_to(r) for r in roots):
        return MeshFile(uri, real)
    return MeshFile(uri, real, _why_outside(uri, found))


def warn_outside(robot, skipped: list[MeshFile]) -> None:
    """One :class:`OutsideMeshWarning` naming the files skipped and how to allow them."""
    if not skipped:
        return
    names = "; ".join(f"{m.uri} → {m.path} ({m.outside})" for m in skipped)
    warnings.warn(
        f"{len(skipped)} mesh file(s) of {robot.name!r} lie outside the URDF's folder and its "
        f"package directories and were not drawn (a saved page must not carry other local "
        f"files): {names}. Pass package_dirs= to load_robot for a folder you trust, or "
        "allow_outside_meshes=True (stiffkit view --allow-outside-meshes) to draw them",
        OutsideMeshWarning, stacklevel=3)
