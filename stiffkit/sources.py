"""Where a robot comes from: a URDF or MJCF file, URDF/MJCF text, a bundled model or
example-robot-data.

Resolution order for a string ``source``: XML text (starts with ``<``), an existing file, a
bundled model name (``stiffkit.bundled_models()``), an example-robot-data name
(``stiffkit.example_robot_names()``). The root element tells the format: ``<robot>`` is URDF,
``<mujoco>`` is MJCF (MuJoCo). The text is checked here before any other parser sees it:

- entity declarations (the "billion laughs" expansion, external entities) are refused outright;
- namespaced names (``drake:acceleration``) are read as plain names, as urdfdom does;
- URDF links and joints must form one tree;
- the model must fit what can be loaded safely (:data:`MAX_LINKS` links or bodies,
  :data:`MAX_MOVABLE_JOINTS` movable joints; see :class:`~stiffkit.errors.ModelTooLarge`).
"""

from __future__ import annotations

import difflib
import os
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any
from xml.parsers import expat

from .errors import ModelTooLarge, RobotSourceError, UrdfError

__all__ = ["UrdfSource", "resolve_source", "bundled_models", "example_robot_names", "bundled_dir",
           "parse_xml", "MAX_LINKS", "MAX_MOVABLE_JOINTS"]

#: Most links (URDF) or bodies (MJCF) accepted. Pinocchio's model builders recurse once per link
#: of a chain (about 2 KiB of C++ stack each: a 4,000-link chain overflows the default 8 MiB
#: stack); stiffkit builds in a thread with a 256 MiB stack, 10x the need at this limit.
MAX_LINKS = 10_000
#: Most movable joints (velocity coordinates) accepted: ``pinocchio.Data`` holds eight
#: nv × nv × nv tensors (about 64·nv³ bytes: 0.5 GB at nv = 200, 8 GB at nv = 500).
MAX_MOVABLE_JOINTS = 200

_URDF_MOVABLE = {"revolute": 1, "continuous": 1, "prismatic": 1, "floating": 6, "planar": 3}
_MJCF_DOFS = {"hinge": 1, "slide": 1, "ball": 3, "free": 6}


@dataclass(frozen=True)
class UrdfSource:
    """A robot description (URDF or MJCF) resolved to its text and location.

    Attributes
    ----------
    name : str
        Robot name (the ``<robot name=...>`` / ``<mujoco model=...>`` attribute, or the
        bundled/example-robot-data name).
    xml : str
        The text.
    path : Path or None
        The file, when there is one (None for text).
    kind : str
        ``file``, ``xml``, ``bundled`` or ``example-robot-data``.
    package_dirs : tuple of Path
        Directories searched for ``package://`` mesh URIs.
    lookup_name : str or None
        The bundled/example-robot-data name used to find a bundled spec.
    format : str
        ``urdf`` or ``mjcf``.
    root : xml.etree.ElementTree.Element
        The parsed text (read-only by convention: parse ``xml`` again to edit a copy).
    """

    name: str
    xml: str
    path: Path | None
    kind: str
    package_dirs: tuple[Path, ...] = ()
    lookup_name: str | None = None
    format: str = "urdf"
    root: Any = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.root is None:  # built by hand: parse (and guard) the text here
            object.__setattr__(self, "root", parse_xml(self.xml, self.name))

    @property
    def sidecar(self) -> Path | None:
        """The spec file the sidecar lookup reads: ``<stem>.stiffness.toml`` next to the file."""
        if self.path is None:
            return None
        return self.path.with_name(self.path.stem + ".stiffness.toml")


def bundled_dir() -> Path:
    """The folder of bundled URDFs and specs (inside the wheel, or ``urdf/`` in a checkout)."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "urdf", here.parent / "urdf"):
        if candidate.is_dir():
            return candidate
    raise RobotSourceError(  # pragma: no cover - a broken installation
        f"bundled URDF folder not found next to {here}; reinstall stiffkit"
    )


def bundled_models() -> tuple[str, ...]:
    """Names of the bundled robot models (``urdf/*.urdf``)."""
    return tuple(sorted(p.stem for p in bundled_dir().glob("*.urdf")))


@lru_cache(maxsize=1)
def _erd_loaders() -> dict:
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - a core dependency
        return {}
    return dict(ROBOTS)


def example_robot_names() -> tuple[str, ...]:
    """Names that example-robot-data can load (URDF-based ones)."""
    return tuple(sorted(n for n, loader in _erd_loaders().items() if loader.urdf_filename))


def _erd_path(name: str) -> tuple[Path, tuple[Path, ...]]:
    from example_robot_data.robots_loader import getModelPath

    loader = _erd_loaders()[name]
    rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    model_path = Path(getModelPath(rel))
    path = (model_path / rel).resolve()
    return path, ((model_path / "../..").resolve(), model_path.resolve())


def _short(text: str, n: int = 60) -> str:
    return repr(text) if len(text) <= n else repr(text[:n]) + f"… ({len(text)} characters)"


def _unknown_name_message(source: str) -> str:
    names = list(bundled_models()) + list(example_robot_names())
    close = difflib.get_close_matches(source, names, n=5, cutoff=0.6)
    if not close:
        close = [n for n in names if source.lower() in n.lower()][:5]
    hint = (f"closest names: {', '.join(close)}" if close else
            f"bundled models: {', '.join(bundled_models())}")
    return (
        f"unknown robot {_short(source)}: not a file, not URDF/MJCF text and not a model name "
        f"({hint}; stiffkit.example_robot_names() lists all {len(example_robot_names())} "
        "example-robot-data names)"
    )


def _package_dirs(package_dirs) -> tuple[Path, ...]:
    if package_dirs is None:
        return ()
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    try:
        items = list(package_dirs)
    except TypeError:
        raise RobotSourceError(
            "package_dirs must be a list of directories (str or path-like), got "
            f"{type(package_dirs).__name__}"
        ) from None
    bad = [p for p in items if not isinstance(p, (str, os.PathLike))]
    if bad:
        raise RobotSourceError(
            f"package_dirs must be a list of directories (str or path-like); {bad[0]!r} is a "
            f"{type(bad[0]).__name__}"
        )
    return tuple(Path(p).expanduser().resolve() for p in items)


def _is_file(path: Path) -> tuple[bool, bool]:
    """(is a file, exists); a name the OS cannot take (too long, NUL byte) is neither."""
    try:
        return path.is_file(), path.exists()
    except (OSError, ValueError):
        return False, False


def _clean(text: str) -> str:
    """The text without a byte-order mark, surrounding blanks and trailing NUL bytes (TinyXML,
    under urdfdom, ignores them; expat does not)."""
    return text.lstrip("\ufeff").strip().rstrip("\x00").rstrip()


def resolve_source(source: str | os.PathLike, package_dirs=None) -> UrdfSource:
    """Resolve ``source`` to a checked :class:`UrdfSource`.

    Raises
    ------
    RobotSourceError
        When the file does not exist or the name is unknown (the message gives close names).
    UrdfError
        When the text is not XML, neither URDF nor MJCF, or not a kinematic tree;
        :class:`~stiffkit.errors.ModelTooLarge` beyond the size limits.
    """
    extra_dirs = _package_dirs(package_dirs)
    if isinstance(source, os.PathLike):
        source = os.fspath(source)
    if not isinstance(source, str):
        raise RobotSourceError(
            "robot source must be a path, URDF/MJCF text or a model name, got "
            f"{type(source).__name__}"
        )
    text = _clean(source)
    if not text:
        raise RobotSourceError("robot source is empty: give a URDF path, URDF text or a name")
    if text.startswith("<"):
        root, fmt = check_model(text, "URDF text")
        return UrdfSource(_model_name(root, fmt), text, None, "xml", extra_dirs, None, fmt, root)
    path = Path(text).expanduser()
    is_file, exists = _is_file(path)
    if text.lower().endswith(".toml"):
        raise RobotSourceError(
            f"{_short(text)} is a stiffness spec (TOML), not a robot: give the URDF (or MJCF) "
            f"as ROBOT and pass the spec with --spec {text} (spec= in Python)"
        )
    if is_file:
        xml = _read(path)
        root, fmt = check_model(xml, str(path))
        path = path.resolve()
        return UrdfSource(_model_name(root, fmt), xml, path, "file", extra_dirs + (path.parent,),
                          None, fmt, root)
    if exists:
        from ._paths import describe_path

        raise RobotSourceError(f"{text!r} is {describe_path(path)}, not a regular file, so not "
                               "a URDF file")
    if text in bundled_models():
        p = bundled_dir() / f"{text}.urdf"
        xml = _read(p)
        root, fmt = check_model(xml, str(p))
        return UrdfSource(text, xml, p, "bundled", extra_dirs + (p.parent,), text, fmt, root)
    if text in example_robot_names():
        p, dirs = _erd_path(text)
        xml = _read(p)
        root, fmt = check_model(xml, str(p))
        return UrdfSource(text, xml, p, "example-robot-data", extra_dirs + dirs, text, fmt, root)
    looks_like_path = os.sep in text or text.lower().endswith((".urdf", ".xml", ".mjcf"))
    if looks_like_path and len(text) < 4096:
        raise RobotSourceError(f"URDF file not found: {text!r}")
    raise RobotSourceError(_unknown_name_message(text))


def _model_name(root, fmt: str) -> str:
    return (root.get("model") if fmt == "mjcf" else root.get("name")) or "robot"


def _read(path: Path) -> str:
    try:
        return _clean(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise UrdfError(f"{str(path)!r} is not a text (UTF-8) file, so not a URDF") from None
    except OSError as exc:
        raise RobotSourceError(f"cannot read {str(path)!r}: {exc.strerror}") from None


def parse_xml(text: str, where: str = "XML") -> ET.Element:
    """Parse ``text`` into a new ElementTree, refusing DTD entity declarations.

    Entity declarations are refused before anything expands them ("billion laughs", external
    entities: XXE). Namespace prefixes are not processed, so ``drake:acceleration`` is a plain
    attribute name, as it is for urdfdom and Pinocchio's parsers. Raises :class:`UrdfError`.
    """
    parser = expat.ParserCreate()  # no namespace separator: prefixes stay part of the names
    builder = ET.TreeBuilder()

    def refuse(*_args) -> None:
        raise UrdfError(
            f"{where}: XML entity declarations are not allowed in a robot model (entity "
            "expansion, 'billion laughs', and external entities are refused)"
        )

    parser.EntityDeclHandler = refuse
    parser.UnparsedEntityDeclHandler = refuse
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    parser.buffer_text = True
    try:
        parser.Parse(text.encode("utf-8"), True)
    except expat.ExpatError as exc:
        raise UrdfError(f"{where}: not well-formed XML ({exc})") from None
    return builder.close()


def check_model(text: str, where: str) -> tuple[ET.Element, str]:
    """Parse and check a robot model; return its root element and format (``urdf``/``mjcf``)."""
    root = parse_xml(text, where)
    if root.tag == "robot":
        check_urdf_tree(root, where)
        return root, "urdf"
    if root.tag == "mujoco":
        _check_mjcf_size(root, where)
        return root, "mjcf"
    hint = " (SDF is not supported: convert it to URDF)" if root.tag == "sdf" else ""
    raise UrdfError(
        f"{where}: XML but not a robot model (root element is <{root.tag}>, not <robot> (URDF) "
        f"or <mujoco> (MJCF)){hint}"
    )


def _too_large(where: str, what: str, count: int, limit: int, why: str) -> ModelTooLarge:
    return ModelTooLarge(f"{where}: {count} {what}, more than stiffkit accepts ({limit}): {why}")


def _check_size(where: str, n_links: int, n_movable: int, unit: str) -> None:
    if n_links > MAX_LINKS:
        raise _too_large(where, unit, n_links, MAX_LINKS,
                         "Pinocchio's model builder recurses once per link and would overflow "
                         "its stack")
    if n_movable > MAX_MOVABLE_JOINTS:
        raise _too_large(where, "movable joint coordinates", n_movable, MAX_MOVABLE_JOINTS,
                         "Pinocchio's Data would need about "
                         f"{64 * n_movable ** 3 / 2 ** 30:.3g} GiB (64·nv³ bytes)")


def _check_mjcf_size(root: ET.Element, where: str) -> None:
    bodies = list(root.iter("body"))
    dofs = sum(_MJCF_DOFS.get(j.get("type", "hinge"), 1) for j in root.iter("joint"))
    dofs += 6 * sum(1 for _ in root.iter("freejoint"))
    _check_size(where, len(bodies), dofs, "bodies")


def check_urdf_tree(root: ET.Element, where: str) -> None:
    """Raise :class:`UrdfError` unless the URDF's links and joints form one tree of a size that
    loads safely: a joint naming a link that does not exist, a link with two parents (a loop),
    several roots, or too many links or movable joints."""
    links = [e.get("name") for e in root.findall("link")]
    if not links:
        raise UrdfError(f"{where}: the URDF has no <link>")
    link_set = set(links)
    if None in link_set or len(link_set) != len(links):
        dup = sorted(n for n, k in Counter(links).items() if k > 1 and n is not None)
        raise UrdfError(f"{where}: every <link> needs a unique name (duplicates: {dup})")
    joints = root.findall("joint")
    movable = sum(_URDF_MOVABLE.get(j.get("type", ""), 0) for j in joints
                  if j.find("mimic") is None)
    _check_size(where, len(links), movable, "links")
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for joint in joints:
        jname = joint.get("name")
        p_el, c_el = joint.find("parent"), joint.find("child")
        if p_el is None or c_el is None:
            raise UrdfError(
                f"{where}: joint {jname!r} needs <parent link=...> and <child link=...>"
            )
        parent, child = p_el.get("link"), c_el.get("link")
        for role, link in (("parent", parent), ("child", child)):
            if link not in link_set:
                raise UrdfError(
                    f"{where}: joint {jname!r} names {role} link {link!r}, which is not a <link> "
                    "of the URDF"
                )
        if child in parent_of:
            raise UrdfError(
                f"{where}: link {child!r} has two parent joints (a link loop); a URDF must be a "
                "tree — express loops as [[closures]] in the stiffness spec"
            )
        parent_of[child] = parent
        children.setdefault(parent, []).append(child)
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1:
        if not roots:
            raise UrdfError(f"{where}: the links form a loop (no root link); a URDF must be a tree")
        shown = ", ".join(roots[:10]) + (", ..." if len(roots) > 10 else "")
        raise UrdfError(
            f"{where}: the URDF has {len(roots)} root links ({shown}); it must have exactly one"
        )
    seen_links, stack = set(), [roots[0]]
    while stack:
        link = stack.pop()
        seen_links.add(link)
        stack.extend(children.get(link, []))
    if len(seen_links) != len(links):
        loop = sorted(link_set - seen_links)
        raise UrdfError(f"{where}: links {loop} form a loop detached from the root {roots[0]!r}")
