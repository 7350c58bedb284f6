r"""Branch labels of inverse-kinematics solutions: shoulder, elbow and wrist signs of 6R arms.

For a serial arm whose frame is moved by six revolute joints with joint 2 parallel to joint 3
(the anthropomorphic arms: FANUC, KUKA, ABB, and the UR family), with joint origins ``o_i``,
world axes ``z_i`` and the wrist point ``w``, the point of axis 6 nearest axis 5 (the wrist
centre of a spherical wrist; for the UR family the point where axes 5 and 6 meet; the same
point for every solution of a pose):

shoulder ``front`` / ``back``
    :math:`s = (w - o_1)\cdot(z_2 \times z_1)`: on which side of the first axis the wrist lies,
    ``front`` being the side of the zero configuration (each joint at 0, clipped to its limits);
elbow ``up`` / ``down``
    :math:`e\,s > 0` with :math:`e = ((o_3 - o_2) \times (o_4 - o_3))\cdot z_3`: ``up`` when
    the elbow lies above the line from joint 2 to joint 4, seen from the side the wrist is on
    (the sign is invariant under a flip of the URDF's axis directions);
wrist ``+`` / ``-``
    the sign of :math:`(z_4 \times z_6)\cdot z_5`, the sine of the angle from axis 4 to axis 6
    about axis 5 (for a spherical wrist, the sign of joint 5 up to the URDF's axis directions).

A sign within ``1e-9`` (relative) of zero is a singular configuration and shows as ``0``
(e.g. ``wrist 0``). Other arms get an index label ``branch <k>``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["branch_signs", "branch_label", "has_arm_labels"]

_TOL = 1e-9


def _axes(chain, batch):
    """World origins (k, n, 3) and axes (k, n, 3) of the chain's joints."""
    R = batch.joint_rotations  # (k, 3, 3, n)
    o = np.transpose(batch.joint_origins, (0, 2, 1))
    z = np.stack([np.einsum("rcn,c->nr", R[i], j.axis) for i, j in enumerate(chain.joints)])
    return o, z


def has_arm_labels(chain) -> bool:
    """True when the chain is a 6R arm with joint 2 parallel to joint 3 (module docstring)."""
    if getattr(chain, "_arm", None) is None:
        ok = len(chain.joints) == 6 and all(j.kind != "prismatic" for j in chain.joints)
        if ok:
            b = chain.kinematics(np.clip(np.zeros((1, chain.robot.nv)), chain.lower,
                                         chain.upper))
            _, z = _axes(chain, b)
            ok = bool(np.linalg.norm(np.cross(z[1, 0], z[2, 0])) < 1e-9)
            chain._arm_reference = _raw(chain, b)[0][0] if ok else 0.0
        chain._arm = ok
    return chain._arm


def _wrist_point(o5, z5, o6, z6) -> np.ndarray:
    """The point of the line ``o6 + u z6`` nearest the line ``o5 + t z5`` (n, 3)."""
    d = o6 - o5
    b = np.einsum("ni,ni->n", z5, z6)
    den = 1.0 - b * b
    u = (b * np.einsum("ni,ni->n", z5, d) - np.einsum("ni,ni->n", z6, d)) / np.where(
        den > 1e-12, den, 1.0)
    return o6 + np.where(den > 1e-12, u, 0.0)[:, None] * z6


def _raw(chain, batch):
    o, z = _axes(chain, batch)
    w = _wrist_point(o[4], z[4], o[5], z[5])
    s = np.einsum("ni,ni->n", w - o[0], np.cross(z[1], z[0]))
    e = np.einsum("ni,ni->n", np.cross(o[2] - o[1], o[3] - o[2]), z[2])
    f = np.einsum("ni,ni->n", np.cross(z[3], z[5]), z[4])
    L = chain.length
    return s / L, e / L**2, f


def branch_signs(chain, batch) -> np.ndarray | None:
    """``(n, 3)`` signs (+1, -1, 0) of shoulder, elbow and wrist, or None for other arms."""
    if not has_arm_labels(chain):
        return None
    s, e, f = _raw(chain, batch)
    ref = chain._arm_reference
    shoulder = np.sign(s) * (np.sign(ref) if abs(ref) > _TOL else 1.0)
    elbow = np.sign(e * s)
    wrist = np.sign(f)
    out = np.stack([shoulder, elbow, wrist], axis=1)
    out[np.abs(np.stack([s, e * s, f], axis=1)) <= _TOL] = 0.0
    return out


def branch_label(signs) -> str:
    """``"front, elbow up, wrist +"`` from one row of :func:`branch_signs`."""
    s, e, w = (int(v) for v in signs)
    shoulder = {1: "front", -1: "back", 0: "shoulder 0"}[s]
    elbow = {1: "elbow up", -1: "elbow down", 0: "elbow 0"}[e]
    wrist = {1: "wrist +", -1: "wrist -", 0: "wrist 0"}[w]
    return f"{shoulder}, {elbow}, {wrist}"
