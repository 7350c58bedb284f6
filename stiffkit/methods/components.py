r"""Method ``components``: the Component Matrix Formulation (Gonçalves et al. 2016, §2.1.3).

.. math:: \tau_L = A\,\tau, \qquad \Delta x_L = B\,\tau_L, \qquad \Delta x = D\,\Delta x_L,
          \qquad C = D\,B\,A, \qquad K = (D\,B\,A)^{-1}

for a serial chain whose components, base first, are every joint on the path to the result
frame (its spring, ``B_j = c_j S_j S_jᵀ`` with ``S_j`` the joint's motion axis in its frame),
joint bearings, link beam segments and links given as 6x6 matrices (:mod:`stiffkit.links`,
:mod:`stiffkit.link_matrix`). Component ``e`` has its own frame ``E``; with ``X_e`` the twist
transform from ``E`` to the result frame (:func:`stiffkit.links.element_transform`):

- ``A`` (6n, 6): block ``A_e = X_eᵀ`` gives the wrench [N, N·m] that component ``e`` carries, at
  E's origin in E's axes, from the end-effector wrench (the statics of the chain beyond ``e``);
- ``B`` (6n, 6n): block-diagonal, ``B_e`` the component's compliance in E;
- ``D`` (6, 6n): block ``D_e = X_e`` carries a small deflection of component ``e`` (a twist in E)
  to the end-effector displacement (the kinematics of the chain beyond ``e``).

``D = Aᵀ`` (virtual work), and ``C`` equals method ``vjm`` to round-off; what this method adds
is the wrench each component carries (:func:`component_loads`). Rigid joints are components
with ``B_j = 0``: they carry wrenches but do not deflect.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._arrays import readonly
from ..errors import InputError, NotImplementedMethod
from ..frames import LOCAL
from ..links import Element, compliant_elements, element_transform, path_joints
from ..robot import Robot
from ..state import KinematicState, as_wrench
from .joints import joint_compliances

__all__ = ["components_compliance", "component_elements", "component_loads", "ComponentLoads"]


def component_elements(robot: Robot, frame: str) -> tuple[Element, ...]:
    """The components that carry load to ``frame``, base first: per joint on the path its
    spring (kind ``"joint"``, frame E = the joint frame), then its bearing and link elements.

    Raises :class:`NotImplementedMethod` for mimic joints on the path (their coordinate is
    another joint's).
    """
    c = joint_compliances(robot)
    model = robot.model
    chain = path_joints(robot, model.frames[robot.frame_id(frame)].parentJoint)
    by_joint: dict[int, list[Element]] = {}
    for e in compliant_elements(robot, frame):
        by_joint.setdefault(e.joint_id, []).append(e)
    movable = {j.id: j for j in robot.joints}
    out: list[Element] = []
    for jid in chain:
        if jid > 0:
            if jid not in movable:
                raise NotImplementedMethod(
                    f"method 'components': joint {model.names[jid]!r} mimics another joint; "
                    "use method 'vjm'")
            j = movable[jid]
            S = np.zeros(6)  # the joint's motion in its frame: [axis; 0] or [0; axis]
            if j.kind == "prismatic":
                S[:3] = j.axis
            else:
                S[3:] = j.axis
            B = c[j.idx_v] * np.outer(S, S)
            B.setflags(write=False)
            out.append(Element(f"joint {j.name}", "joint", j.name, jid, pin.SE3.Identity(), B,
                               0.0, np.zeros(3)))
        out.extend(by_joint.get(jid, ()))
    return tuple(out)


def components_compliance(robot: Robot, state: KinematicState, frame: str,
                          reference_frame: str):
    """``C = D B A`` at ``frame``; returns (C, c, J, details) with ``details["A"]``, ``"B"``,
    ``"D"`` and ``"components"`` (names, in block order) and ``"component_kinds"``."""
    c = joint_compliances(robot)
    J = state.frame_jacobian(frame, reference_frame)
    elements = component_elements(robot, frame)
    oMf = state.frame_placement(frame)
    local = reference_frame == LOCAL
    # the reference frame of the end wrench/displacement: origin at the frame, its axes or the
    # world's
    oMr = oMf if local else pin.SE3(np.eye(3), oMf.translation)
    n = len(elements)
    A = np.zeros((6 * n, 6))
    B = np.zeros((6 * n, 6 * n))
    D = np.zeros((6, 6 * n))
    placements = np.zeros((n, 4, 4))
    for k, e in enumerate(elements):
        oMi = state.joint_placement(e.joint_id)
        oME = oMi * e.placement
        blk = slice(6 * k, 6 * k + 6)
        A[blk] = oME.actInv(oMr).dualAction  # statics: the end wrench moved to E
        B[blk, blk] = e.compliance
        D[:, blk] = element_transform(oMi, e, oMf, local)  # kinematics: E's twist to the end
        placements[k] = oME.homogeneous
    C = D @ B @ A
    details = {"A": readonly(A), "B": readonly(B), "D": readonly(D),
               "components": tuple(e.name for e in elements),
               "component_kinds": tuple(e.kind for e in elements),
               "component_placements": readonly(placements)}
    return 0.5 * (C + C.T), c, J, details


@dataclass(frozen=True)
class ComponentLoads:
    """What each component carries and how it deflects under one end-effector wrench.

    Attributes
    ----------
    names : tuple of str
        Components in block order (base first).
    wrenches : ndarray (n, 6)
        ``A w``: the wrench [N, N·m] each component carries, at its frame's origin in its axes.
    deflections : ndarray (n, 6)
        ``B A w``: each component's deflection [m, rad] in its frame.
    displacements : ndarray (n, 6)
        ``D_e B_e A_e w``: its part of the end displacement [m, rad] in the result's reference
        frame (they sum to ``C w``).
    placements : ndarray (n, 4, 4)
        Each component frame in the world (homogeneous, [m]).
    frame, reference_frame : str
        Of the end-effector wrench and displacement.
    """

    names: tuple[str, ...]
    wrenches: np.ndarray
    deflections: np.ndarray
    displacements: np.ndarray
    placements: np.ndarray
    frame: str
    reference_frame: str

    def table(self) -> str:
        """Wrench carried by each component (force N, moment N·m, in its own frame)."""
        lines = [f"{'component':<34}{'|f| N':>10}{'|m| N·m':>10}{'|δp| mm':>10}{'|δφ| mrad':>11}"]
        for name, w, d in zip(self.names, self.wrenches, self.displacements, strict=True):
            f, m = np.linalg.norm(w[:3]), np.linalg.norm(w[3:])
            dp, dphi = 1e3 * np.linalg.norm(d[:3]), 1e3 * np.linalg.norm(d[3:])
            lines.append(f"{name:<34}{f:>10.4g}{m:>10.4g}{dp:>10.4g}{dphi:>11.4g}")
        return "\n".join(lines)


def component_loads(result, wrench=None) -> ComponentLoads:
    """Per-component loads of a ``components`` result under ``wrench`` (or a Deflection's own).

    Parameters
    ----------
    result : CartesianStiffness or Deflection
        From method ``components``.
    wrench : array-like (6,), optional
        ``[f; m]`` [N, N·m] at the result frame in its reference frame.
    """
    from ..results import Deflection

    if isinstance(result, Deflection):
        w = result.wrench if wrench is None else as_wrench(wrench)
        result = result.result
    elif wrench is None:
        raise InputError("give the end-effector wrench [N, N·m] (or pass a Deflection)")
    else:
        w = as_wrench(wrench)
    if result.method != "components":
        raise InputError(f"component loads need a result of method 'components', not "
                         f"{result.method!r}")
    d = result.details
    n = len(d["components"])
    tau = (d["A"] @ w).reshape(n, 6)
    dx = (d["B"] @ d["A"] @ w).reshape(n, 6)
    D = d["D"].reshape(6, n, 6)
    parts = np.einsum("inj,nj->ni", D, dx)
    return ComponentLoads(d["components"], readonly(tau), readonly(dx), readonly(parts),
                          d["component_placements"], result.frame, result.reference_frame)
