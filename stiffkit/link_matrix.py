r"""A link's compliance given as a 6x6 matrix (a CAD/FEA export) instead of a beam section.

Spec entry (instead of ``section``)::

    [links.forearm.matrix]
    compliance = [[...], ...]        # 6x6, or stiffness = [[...], ...] (its inverse)
    clamped = "forearm"              # where the link was held (default: the link's own frame)
    loaded = "wrist_flange"          # where the loads were applied
    expressed_in = "wrist_flange"    # origin and axes of the matrix (default: loaded)
    units = "mm-N"                   # m-N (default), mm-N, m-kN or mm-kN; angles in rad

The matrix is what an FEA of the link clamped at ``clamped`` and loaded at ``loaded`` gives:
the displacement ``[δp; δφ]`` of the loaded end relative to the clamp per wrench ``[f; m]`` on
it, both at the origin and along the axes of ``expressed_in`` (Pinocchio's convention for a
6-vector "expressed in" a frame). In SI the compliance blocks are [m/N, m/(N·m); rad/N,
rad/(N·m)]; with ``units = "mm-N"`` they are [mm/N, mm/(N·mm); rad/N, rad/(N·mm)] (a stiffness
the inverse units). Each name is a frame fixed to the link (the link frame, a frame welded to it
by a fixed joint) or a child joint of it (its zero position on the link). The matrix must be
symmetric (to 1e-6 after scaling by its diagonal, the printed digits of an export) and positive
definite.

Every method uses the same element (:func:`matrix_element`): frame ``E`` = the ``loaded``
frame, ``C_E = X C Xᵀ`` with ``X`` the twist transform from ``expressed_in`` to ``E``. The link
is a black box: what rides on it (child joints, the result frame, loads, masses) moves with the
loaded end, except what lies at or behind the clamp (the point of the segment clamp → loaded
nearest to it is the clamp), which moves with the link's joint (:func:`rides_on_loaded_end`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .errors import SpecError

if TYPE_CHECKING:  # pragma: no cover
    from .links import Element
    from .robot import Robot

__all__ = ["LinkMatrix", "UNITS", "rides_on_loaded_end", "matrix_links", "matrix_element",
           "frame_on_link", "resolve"]

#: Unit systems of an exported matrix: (length [m], force [N]) of one unit; angles are rad.
UNITS = {"m-N": (1.0, 1.0), "mm-N": (1e-3, 1.0), "m-kN": (1.0, 1e3), "mm-kN": (1e-3, 1e3)}
_KEYS = ("compliance", "stiffness", "clamped", "loaded", "expressed_in", "units")
_SYMMETRY_RTOL = 1e-6  # of the diagonally scaled matrix (exports print ~6-7 digits)
_MIN_SCALED_EIGENVALUE = 1e-12
_LABELS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class LinkMatrix:
    """A link's 6x6 compliance or stiffness between two frames (module docstring).

    Attributes
    ----------
    link : str
        The link it belongs to (for messages).
    matrix : ndarray (6, 6)
        As given, in ``units``.
    kind : {"compliance", "stiffness"}
    loaded, clamped, expressed_in : str or None
        Frame (or child joint) names; ``clamped`` None is the link's own frame,
        ``expressed_in`` None is ``loaded``.
    units : str
        One of :data:`UNITS`.
    """

    link: str
    matrix: np.ndarray
    kind: str
    loaded: str
    clamped: str | None = None
    expressed_in: str | None = None
    units: str = "m-N"

    def __post_init__(self) -> None:
        where = f"links.{self.link}.matrix"
        if self.kind not in ("compliance", "stiffness"):
            raise SpecError(f"{where}: kind must be 'compliance' or 'stiffness', got {self.kind!r}")
        if self.units not in UNITS:
            raise SpecError(f"{where}.units: {self.units!r} is unknown; valid units are "
                            + ", ".join(UNITS) + " (length-force; angles in rad)")
        for key in ("loaded", "clamped", "expressed_in"):
            v = getattr(self, key)
            if (v is not None or key == "loaded") and (not isinstance(v, str) or not v):
                raise SpecError(f"{where}.{key}: expected a frame name, got {v!r}")
        where = f"{where}.{self.kind}"
        try:
            M = np.array(self.matrix, dtype=float)
        except (TypeError, ValueError):
            raise SpecError(f"{where}: expected 6 rows of 6 numbers") from None
        if M.shape != (6, 6):
            raise SpecError(f"{where}: expected a 6x6 matrix (6 rows of 6 numbers), got shape "
                            f"{M.shape}")
        if not np.all(np.isfinite(M)):
            raise SpecError(f"{where}: all 36 entries must be finite numbers")
        _check_spd(M, where)
        M.setflags(write=False)
        object.__setattr__(self, "matrix", M)

    @property
    def compliance_si(self) -> np.ndarray:
        """The compliance [m/N, m/(N·m); rad/N, rad/(N·m)] at ``expressed_in`` (6, 6)."""
        length, force = UNITS[self.units]
        disp = np.r_[np.full(3, length), np.ones(3)]  # one unit of δp, δφ in SI
        load = np.r_[np.full(3, force), np.full(3, force * length)]  # of f, m
        M = 0.5 * (self.matrix + self.matrix.T)
        if self.kind == "stiffness":
            M = np.linalg.inv(load[:, None] * M / disp[None, :])
        else:
            M = disp[:, None] * M / load[None, :]
        return 0.5 * (M + M.T)

    @classmethod
    def from_dict(cls, link: str, table: Any) -> LinkMatrix:
        where = f"links.{link}.matrix"
        if not isinstance(table, dict):
            raise SpecError(f"{where}: expected a table with compliance (or stiffness), loaded, "
                            f"..., got {table!r}")
        unknown = sorted(set(table) - set(_KEYS))
        if unknown:
            raise SpecError(f"{where}: unknown key(s) {unknown}; valid keys are {list(_KEYS)}")
        given = [k for k in ("compliance", "stiffness") if k in table]
        if len(given) != 1:
            raise SpecError(f"{where}: give exactly one of 'compliance' or 'stiffness' (6 rows of"
                            " 6 numbers)")
        if "loaded" not in table:
            raise SpecError(f"{where}: missing 'loaded' (the frame where the loads were applied)")
        return cls(link, table[given[0]], given[0], table["loaded"], table.get("clamped"),
                   table.get("expressed_in"), table.get("units", "m-N"))

    def to_dict(self) -> dict:
        out: dict[str, Any] = {self.kind: self.matrix.tolist(), "loaded": self.loaded}
        for key in ("clamped", "expressed_in"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.units != "m-N":
            out["units"] = self.units
        return out


def _check_spd(M: np.ndarray, where: str) -> None:
    """Symmetric (to the printed digits) and positive definite, scale-invariantly."""
    d = np.diag(M)
    if np.any(d <= 0):
        i = int(np.argmax(d <= 0))
        raise SpecError(f"{where}: not positive definite: diagonal entry [{_LABELS[i]}, "
                        f"{_LABELS[i]}] is {d[i]:.6g} (it must be > 0)")
    s = 1.0 / np.sqrt(d)
    S = s[:, None] * M * s[None, :]
    asym = np.abs(S - S.T)
    if asym.max() > _SYMMETRY_RTOL:
        i, j = np.unravel_index(int(np.argmax(asym)), asym.shape)
        raise SpecError(f"{where}: not symmetric: entry [{_LABELS[i]}, {_LABELS[j]}] is "
                        f"{M[i, j]:.6g} but [{_LABELS[j]}, {_LABELS[i]}] is {M[j, i]:.6g}")
    lam = float(np.linalg.eigvalsh(0.5 * (S + S.T)).min())
    if lam <= _MIN_SCALED_EIGENVALUE:
        raise SpecError(f"{where}: not positive definite: smallest eigenvalue after scaling by "
                        f"its diagonal is {lam:.3g} (it must be > 0)")


# --------------------------------------------------------------------------- on a robot
def frame_on_link(robot: Robot, link: str, name: str, key: str) -> pin.SE3:
    """Placement [m] in the link's *joint* frame of a frame fixed to ``link``, or of a child
    joint of it at its zero position; :class:`SpecError` naming the valid names otherwise."""
    model = robot.model
    jid = int(model.frames[robot.link_frame_id(link)].parentJoint)
    where = f"links.{link}.matrix.{key}"
    if model.existFrame(name):
        f = model.frames[model.getFrameId(name)]
        if int(f.parentJoint) == jid:
            return pin.SE3(f.placement)
    if model.existJointName(name):
        c = int(model.getJointId(name))
        if model.parents[c] == jid:
            return pin.SE3(model.jointPlacements[c])
    on_link = [f.name for f in model.frames if int(f.parentJoint) == jid]
    children = [model.names[c] for c in range(1, model.njoints) if model.parents[c] == jid]
    raise SpecError(f"{where}: {name!r} is not a frame fixed to link {link!r}; valid: its frames "
                    f"{on_link} or its child joints {children}")


def rides_on_loaded_end(start: np.ndarray, end: np.ndarray, point: np.ndarray) -> bool:
    """Whether ``point`` moves with a matrix link's loaded end: its nearest point on the
    segment ``start`` (clamp) → ``end`` (loaded) is not the clamp itself."""
    d = np.asarray(end, dtype=float) - np.asarray(start, dtype=float)
    t = float(np.dot(np.asarray(point, dtype=float) - start, d) / np.dot(d, d))
    return t > 1e-9


@lru_cache(maxsize=64)
def matrix_links(robot: Robot) -> dict[int, str]:
    """Joint id → the link on it given by a matrix (at most one compliant link per body)."""
    out: dict[int, str] = {}
    if robot.spec is None:
        return out
    for name, ls in robot.spec.links.items():
        if getattr(ls, "matrix", None) is None:
            continue
        jid = int(robot.model.frames[robot.link_frame_id(name)].parentJoint)
        others = [n for n, o in robot.spec.links.items() if n != name
                  and (o.section is not None or getattr(o, "matrix", None) is not None)
                  and int(robot.model.frames[robot.link_frame_id(n)].parentJoint) == jid]
        if others:
            raise SpecError(f"links {name!r} and {others[0]!r} are welded together (one moving "
                            "body); give the body one compliance (one matrix, or one beam)")
        out[jid] = name
    return out


@lru_cache(maxsize=256)
def resolve(robot: Robot, link: str) -> tuple:
    """(joint id, clamp point (3,), E = loaded placement, C_E) of a matrix link."""
    lm = robot.spec.links[link].matrix
    model = robot.model
    fid = robot.link_frame_id(link)
    jid = int(model.frames[fid].parentJoint)
    clamp = (pin.SE3(model.frames[fid].placement) if lm.clamped is None
             else frame_on_link(robot, link, lm.clamped, "clamped"))
    E = frame_on_link(robot, link, lm.loaded, "loaded")
    F = E if lm.expressed_in is None else frame_on_link(robot, link, lm.expressed_in,
                                                        "expressed_in")
    gap = float(np.linalg.norm(E.translation - clamp.translation))
    if gap < 1e-6:
        raise SpecError(f"links.{link}.matrix: the clamped and loaded frames coincide ({gap:.3g} m "
                        "apart); a compliance between coincident frames is a joint bearing "
                        "(joints.<name>.tilt/radial/axial)")
    X = np.array(E.actInv(F).action)  # twist transform F → E
    C = X @ lm.compliance_si @ X.T
    C = 0.5 * (C + C.T)
    C.setflags(write=False)
    return jid, np.array(clamp.translation), E, C


def check(robot: Robot) -> None:
    """Resolve every matrix link of the spec (frames exist and are on the link)."""
    if robot.spec is None:
        return
    matrix_links(robot)
    for name, ls in robot.spec.links.items():
        if getattr(ls, "matrix", None) is not None:
            resolve(robot, name)


def matrix_element(robot: Robot, link: str, target) -> Element | None:
    """The element of matrix link ``link`` if ``target`` (a point [m] in the link's joint
    frame: the next joint on the path, or the result frame) moves with its loaded end."""
    from .links import Element

    jid, clamp, E, C = resolve(robot, link)
    end = np.array(E.translation)
    if not rides_on_loaded_end(clamp, end, np.asarray(target, dtype=float)):
        return None
    return Element(f"link {link}[matrix]", "matrix", link, jid, E, C,
                   float(np.linalg.norm(end - clamp)), clamp.copy())
