"""Pinocchio models from URDF and MJCF, made ready for stiffkit.

:func:`build_model` runs Pinocchio's parser and then:

1. **splits composite joints** (an MJCF body with several joints) into a chain of 1-DoF joints
   named as in the MJCF, so that every joint has one spring;
2. **orders leaders before their mimic joints** (Pinocchio's URDF builder refuses a mimic joint
   whose leader comes later in its depth-first order, as in example-robot-data's ``romeo``):
   the tree is rebuilt depth first with the branches holding leaders visited first;
3. **locks floating, planar and ball joints** at their neutral configuration;
4. **makes mimic joints follow their leaders** (``pin.transformJointIntoMimic``); a mimic joint
   whose leader is missing, not movable or downstream of it is loaded as an independent joint,
   with a :class:`~stiffkit.errors.ModelWarning` naming it.

The parser runs in a thread with a large stack (Pinocchio's builders recurse once per link) and
with the process's standard output and error captured at the file-descriptor level, so urdfdom's
C++ log lines never reach the terminal: their text becomes the cause in the one-line
:class:`~stiffkit.errors.UrdfError`, or a :class:`~stiffkit.errors.ModelWarning` when the model
loads anyway.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
import threading
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import UrdfError
from .sources import UrdfSource, parse_xml

__all__ = ["BuiltModel", "build_model", "parser_messages", "add_joint_like"]

_STACK_BYTES = 256 * 2**20
_LOCKED_TYPES = ("FreeFlyer", "Planar", "Spherical")


@dataclass(frozen=True)
class BuiltModel:
    """What :func:`build_model` returns.

    Attributes
    ----------
    model : pinocchio.Model
        The model stiffkit uses (mimic joints follow their leaders).
    plain_model : pinocchio.Model
        The same tree with mimic joints left independent (same joint order and names).
    locked : tuple of str
        Joints locked at their neutral configuration (floating, planar, ball).
    mimic : dict of str to str
        Mimic joint → the movable joint it follows.
    notes : tuple of str
        Caveats to warn about (parser messages, mimic joints loaded as independent joints, ...).
    """

    model: Any
    plain_model: Any
    locked: tuple[str, ...]
    mimic: dict
    notes: tuple[str, ...]


# ------------------------------------------------------------------------------ running the parser
def _flush_c_stdio() -> None:
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def _captured_output(lines: list[str]):
    """Send file descriptors 1 and 2 to a temporary file; append its text to ``lines``."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = (os.dup(1), os.dup(2))
    except (OSError, ValueError, AttributeError):  # no usable descriptors: do not capture
        yield
        return
    with tempfile.TemporaryFile() as tmp:
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            _flush_c_stdio()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            tmp.seek(0)
            lines.extend(tmp.read().decode("utf-8", "replace").splitlines())


def parser_messages(lines: list[str]) -> list[str]:
    """urdfdom's log lines without their source locations and level prefixes."""
    out = []
    for line in lines:
        text = line.strip()
        if not text or text.startswith("at line "):
            continue
        for prefix in ("Error:", "Warning:", "Info:", "Debug:"):
            if text.startswith(prefix):
                text = text[len(prefix):].strip()
        if text and text not in out:
            out.append(text)
    return out


def _in_large_stack(fn):
    """Call ``fn()`` in a thread with a large stack; return its value or raise its error."""
    box: dict = {}

    def run() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # re-raised in the caller's thread
            box["error"] = exc

    try:
        old = threading.stack_size(_STACK_BYTES)
    except (ValueError, RuntimeError):  # pragma: no cover - a platform without the option
        return fn()
    try:  # the size applies to threads started while it is set
        thread = threading.Thread(target=run, name="stiffkit-model-builder", daemon=True)
        thread.start()
    finally:
        threading.stack_size(old)
    thread.join()
    if "error" in box:
        raise box["error"]
    return box["value"]


def _urdf_text(src: UrdfSource) -> tuple[str, tuple[str, ...]]:
    """The URDF text for Pinocchio: Bullet's ``spherical`` joints (not URDF, refused by urdfdom)
    become fixed joints, i.e. locked at their neutral pose."""
    if src.root is None or not any(j.get("type") == "spherical" for j in src.root.iter("joint")):
        return src.xml, ()
    root = parse_xml(src.xml)
    names = []
    for joint in root.findall("joint"):
        if joint.get("type") == "spherical":
            joint.set("type", "fixed")
            for el in joint.findall("limit") + joint.findall("axis"):
                joint.remove(el)
            names.append(joint.get("name"))
    return ET.tostring(root, encoding="unicode"), tuple(names)


def _parse(src: UrdfSource, text: str):
    if src.format == "mjcf":
        if src.path is not None:
            return pin.buildModelFromMJCF(str(src.path))
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, f"{src.name}.xml")
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(src.xml)
            return pin.buildModelFromMJCF(path)
    return pin.buildModelFromXML(text, mimic=False)


def _where(src: UrdfSource) -> str:
    return str(src.path) if src.path is not None else f"{src.format.upper()} text {src.name!r}"


def _run_parser(src: UrdfSource, text: str):
    lines: list[str] = []
    error = None
    with _captured_output(lines):
        try:
            model = _in_large_stack(lambda: _parse(src, text))
        except (RuntimeError, ValueError, OSError) as exc:
            error = exc
    messages = parser_messages(lines)
    if error is not None:
        cause = "; ".join(messages) or str(error).strip().splitlines()[0][:300]
        hint = ""
        if "$(" in src.xml or "xacro:" in src.xml:
            hint = " (it looks like xacro: expand it with `xacro FILE > robot.urdf` first)"
        kind = "MJCF" if src.format == "mjcf" else "URDF"
        raise UrdfError(f"{_where(src)}: Pinocchio could not read this {kind}: {cause}{hint}")
    return model, messages


# ------------------------------------------------------------------------------ rebuilding a tree
def _cut(vec, start: int, size: int) -> np.ndarray:
    return np.array(vec, dtype=float)[start:start + size].copy()


def add_joint_like(new, parent: int, jm, placement, name: str, src, q: int, v: int) -> int:
    """Add ``jm`` to ``new`` with the limits, friction and damping that ``src`` holds for it at
    configuration index ``q`` and velocity index ``v``."""
    nq, nv = jm.nq, jm.nv
    jid = new.addJoint(
        parent, jm, placement, name,
        _cut(src.lowerEffortLimit, v, nv), _cut(src.upperEffortLimit, v, nv),
        _cut(src.lowerVelocityLimit, v, nv), _cut(src.upperVelocityLimit, v, nv),
        _cut(src.lowerPositionLimit, q, nq), _cut(src.upperPositionLimit, q, nq),
        _cut(src.positionLimitMargin, q, nq),
        _cut(src.lowerDryFrictionLimit, v, nv), _cut(src.upperDryFrictionLimit, v, nv),
        _cut(src.damping, v, nv),
    )
    return jid


def _rebuild(model, order: list[int], split: dict[int, list[str]]):
    """A copy of ``model`` with its joints added in ``order`` (depth first, parents first) and
    the composite joints in ``split`` replaced by chains of their components (named by the
    list). Frames keep their names, types and placements."""
    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    o2n: dict[int, int] = {0: 0}
    chains: dict[int, list[int]] = {}
    rotor: list[tuple[int, int, int]] = []  # (old idx_v, new idx_v, nv)
    for old in order:
        jm = model.joints[old]
        parent = o2n[model.parents[old]]
        if old in split:
            comp = jm.extract()
            ids = []
            for k in range(comp.njoints):
                sub = comp.joints[k]
                placement = comp.jointPlacements[k]
                if k == 0:
                    placement = model.jointPlacements[old] * placement
                parent = add_joint_like(new, parent, sub, placement, split[old][k], model,
                                        sub.idx_q, sub.idx_v)
                ids.append(parent)
                rotor.append((sub.idx_v, new.joints[parent].idx_v, sub.nv))
            chains[old] = ids
            jid = ids[-1]
        else:
            jid = add_joint_like(new, parent, jm, model.jointPlacements[old], model.names[old],
                                 model, jm.idx_q, jm.idx_v)
            rotor.append((jm.idx_v, new.joints[jid].idx_v, jm.nv))
        new.appendBodyToJoint(jid, model.inertias[old], pin.SE3.Identity())
        o2n[old] = jid
    for attr in ("armature", "rotorInertia", "rotorGearRatio"):
        vec = np.array(getattr(new, attr), dtype=float)
        src = np.asarray(getattr(model, attr), dtype=float)
        for v_old, v_new, nv in rotor:
            vec[v_new:v_new + nv] = src[v_old:v_old + nv]
        setattr(new, attr, vec)
    fmap = {0: 0}
    for k in range(1, model.nframes):
        f = model.frames[k]
        parent_frame = fmap[f.parentFrame]
        if f.type == pin.FrameType.JOINT and f.parentJoint in chains:
            for jid, name in zip(chains[f.parentJoint], split[f.parentJoint], strict=True):
                parent_frame = new.addFrame(pin.Frame(name, jid, parent_frame, pin.SE3.Identity(),
                                                      pin.FrameType.JOINT), False)
            fmap[k] = parent_frame
            continue
        fmap[k] = new.addFrame(pin.Frame(f.name, o2n[f.parentJoint], parent_frame, f.placement,
                                         f.type, f.inertia), False)
    return new


def _children(model) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {i: [] for i in range(model.njoints)}
    for i in range(1, model.njoints):
        out[model.parents[i]].append(i)
    return out


def _depth_first(model, first: dict[int, set[int]]) -> list[int]:
    """Joint ids depth first; among siblings, ``first[c]`` lists siblings to visit before ``c``
    (where possible: a cycle keeps the original order)."""
    children = _children(model)
    order: list[int] = []
    stack: list[list[int]] = [list(children[0])]
    while stack:
        pending = stack[-1]
        if not pending:
            stack.pop()
            continue
        pick = next((c for c in pending if not (first.get(c, set()) & set(pending))), pending[0])
        pending.remove(pick)
        order.append(pick)
        stack.append(list(children[pick]))
    return order


# ------------------------------------------------------------------------------ composite joints
def _composite_names(model, jid: int, src: UrdfSource, n: int) -> list[str]:
    body = next((f.name for f in model.frames
                 if f.parentJoint == jid and f.type == pin.FrameType.BODY), None)
    names: list[str] = []
    if body is not None and src.root is not None:
        el = next((b for b in src.root.iter("body") if b.get("name") == body), None)
        if el is not None:
            joints = [j for j in el.findall("joint") if j.get("type", "hinge") != "free"]
            names = [j.get("name") or f"{body}_joint{k}" for k, j in enumerate(joints)]
    if len(names) != n or len(set(names)) != n:
        base = model.names[jid].removeprefix("Composite_")
        names = [f"{base}_{k}" for k in range(n)]
    return names


# ------------------------------------------------------------------------------ mimic joints
def _mimic_tags(src: UrdfSource) -> dict[str, tuple[str, float, float]]:
    if src.format != "urdf" or src.root is None:
        return {}
    out = {}
    for joint in src.root.findall("joint"):
        m = joint.find("mimic")
        if m is not None and m.get("joint"):
            out[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", "1")),
                                      float(m.get("offset", "0")))
    return out


def _resolve_leaders(tags, movable: set[str], known: set[str]):
    """Follower → (root leader, scaling, offset) through chains; the rest with a reason."""
    resolved, refused = {}, {}
    for follower in tags:
        scale, offset, seen, lead = 1.0, 0.0, {follower}, follower
        while lead in tags:
            nxt, m, o = tags[lead]  # q_lead = m q_nxt + o, so q_follower = scale q_lead + offset
            scale, offset = scale * m, scale * o + offset
            lead = nxt
            if lead in seen:
                refused[follower] = "its mimic chain loops"
                break
            seen.add(lead)
        if follower in refused:
            continue
        if lead not in movable:
            what = "a movable joint" if lead in known else "a joint of the URDF"
            refused[follower] = f"its leader {lead!r} is not {what}"
            continue
        resolved[follower] = (lead, scale, offset)
    return resolved, refused


def _subtrees(model) -> list[set[int]]:
    sub = [{j} for j in range(model.njoints)]
    for j in range(model.njoints - 1, 0, -1):
        sub[model.parents[j]] |= sub[j]
    return sub


def _leaders_first(model, pairs, refused):
    """Sibling precedences so that every leader precedes its follower; pairs where the leader is
    downstream of the follower go to ``refused``. Returns the precedences (None: no change)."""
    ids = {model.names[i]: i for i in range(model.njoints)}
    if all(ids[lead] < ids[f] for f, (lead, _s, _o) in pairs.items()):
        return None
    sub = _subtrees(model)
    first: dict[int, set[int]] = {}
    for f, (lead, _s, _o) in list(pairs.items()):
        F, L = ids[f], ids[lead]
        if F in sub[L]:
            continue
        if L in sub[F]:
            refused[f] = f"its leader {lead!r} is downstream of it"
            del pairs[f]
            continue
        a = F
        while L not in sub[model.parents[a]]:
            a = model.parents[a]
        b = L
        while model.parents[b] != model.parents[a]:
            b = model.parents[b]
        first.setdefault(a, set()).add(b)
    return first


def _apply_mimic(model, pairs, refused):
    ids = {model.names[i]: i for i in range(model.njoints)}
    applied = {}
    for f, (lead, scale, offset) in sorted(pairs.items(), key=lambda kv: -ids[kv[0]]):
        F, L = ids[f], ids[lead]
        if L > F:
            refused[f] = f"its leader {lead!r} comes later in the tree"
            continue
        try:
            model = pin.transformJointIntoMimic(model, L, F, scale, offset)
        except (RuntimeError, ValueError) as exc:
            refused[f] = f"Pinocchio refused it ({exc})"
            continue
        applied[f] = lead
    return model, applied


# ------------------------------------------------------------------------------ entry point
def build_model(src: UrdfSource) -> BuiltModel:
    """Build stiffkit's Pinocchio model of ``src`` (module docstring). Raises UrdfError."""
    text, spherical = _urdf_text(src) if src.format == "urdf" else (src.xml, ())
    model, messages = _run_parser(src, text)
    notes = []
    if messages:
        notes.append(f"the {src.format.upper()} parser reported: " + "; ".join(messages))
    if spherical:
        notes.append(f"Bullet 'spherical' joint(s) {', '.join(spherical)} locked at their "
                     "neutral pose (URDF has no ball joint; stiffkit models 1-DoF joints)")
    split = {i: _composite_names(model, i, src, model.joints[i].extract().njoints)
             for i in range(1, model.njoints) if "Composite" in model.joints[i].shortname()}
    one_dof = {model.names[i] for i in range(1, model.njoints) if model.joints[i].nv == 1}
    tags = {f: t for f, t in _mimic_tags(src).items() if f in one_dof}  # a fixed one: ignored
    movable = one_dof - set(tags)
    pairs, refused = _resolve_leaders(tags, movable, set(model.names))
    first = _leaders_first(model, pairs, refused) if pairs else None
    if split or first is not None:
        order = _depth_first(model, first or {})
        model = _rebuild(model, order, split)
    locked_ids = [i for i in range(1, model.njoints)
                  if any(t in model.joints[i].shortname() for t in _LOCKED_TYPES)]
    locked = spherical + tuple(model.names[i] for i in locked_ids)
    inner = [model.names[i] for i in locked_ids
             if model.parents[i] != 0 and "Spherical" in model.joints[i].shortname()]
    if inner:
        notes.append(f"ball joint(s) {', '.join(inner)} locked at their neutral configuration "
                     "(stiffkit models 1-DoF joints): they are rigid in every result")
    if locked_ids:
        model = pin.buildReducedModel(model, locked_ids, pin.neutral(model))
    plain = model
    model, applied = _apply_mimic(model, pairs, refused) if pairs else (model, {})
    if refused:
        notes.append("mimic joint(s) loaded as independent joints: " + "; ".join(
            f"{f} ({why})" for f, why in refused.items()))
    return BuiltModel(model, plain, locked, applied, tuple(notes))
