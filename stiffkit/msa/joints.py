r"""Joint elements: two coincident nodes coupled in all DOFs except those the joint releases.

A joint works in its local joint frame, whose axes are the columns of ``frame`` (a rotation
matrix, local → global). Revolute and prismatic joints act about/along local ``z``. The six
local directions are ``[tx, ty, tz, rx, ry, rz]``: relative translation [m] and rotation [rad]
of node ``b`` with respect to node ``a``,

.. math:: \Delta = \begin{bmatrix} F^T & 0 \\ 0 & F^T \end{bmatrix} (u_b - u_a).

Each direction is *rigid* (stiffness ``inf``: an exact constraint :math:`\Delta_i = 0`, never a
penalty spring), *elastic* (finite stiffness :math:`k_i > 0`: a spring, Gonçalves et al. 2016
eq. 29, :math:`K_{joint} = [K_c, -K_c; -K_c, K_c]`) or *free* (stiffness 0). A weld may instead
couple all six directions through one full 6×6 ``stiffness_matrix`` (a link compliance from
CAD/FEA, :mod:`stiffkit.link_matrix`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["Joint", "JOINT_KINDS", "frame_from_axis"]

#: Local directions each kind of joint releases (indices into [tx, ty, tz, rx, ry, rz]).
JOINT_KINDS: dict[str, tuple[int, ...]] = {
    "weld": (),
    "revolute": (5,),
    "prismatic": (2,),
    "spherical": (3, 4, 5),
}
_DIRECTION_NAMES = ("tx", "ty", "tz", "rx", "ry", "rz")


def frame_from_axis(axis) -> np.ndarray:
    """A right-handed joint frame whose local z is ``axis`` (deterministic choice of x, y).

    Parameters
    ----------
    axis : (3,) array
        Joint axis [-] in global coordinates, any non-zero length.

    Returns
    -------
    (3, 3) array
        Columns = local x, y, z in global coordinates; the identity for ``axis = (0, 0, 1)``.
    """
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(a)))] = 1.0
    x = helper - helper.dot(a) * a
    x /= np.linalg.norm(x)
    y = np.cross(a, x)
    return np.column_stack([x, y, a])


def _vector3(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(3, float(a))
    if a.shape != (3,) or np.isnan(a).any() or (a < 0).any():
        raise InputError(
            f"Joint.{name} must be one number or three numbers >= 0 (inf = rigid), got {value!r}"
        )
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Joint:
    """A joint between two coincident nodes ``node_a`` and ``node_b``.

    Parameters
    ----------
    node_a, node_b : int
        Indices of the two nodes (same position); relative motion is ``b`` with respect to
        ``a``.
    kind : {"weld", "revolute", "prismatic", "spherical"}
        What the joint releases: nothing; rotation about the axis; translation along the axis;
        all three rotations.
    axis : (3,) array, optional
        Joint axis [-] in global coordinates (revolute, prismatic). Sets ``frame`` to
        :func:`frame_from_axis` when ``frame`` is not given.
    spring : float or (3,) array
        Stiffness of the released direction(s): [N·m/rad] for revolute and spherical (three
        values about local x, y, z allowed), [N/m] for prismatic. ``0`` (default) = free,
        ``inf`` = locked. Not allowed for a weld.
    translational : float or (3,) array
        Stiffness [N/m] of the coupled translations along local x, y, z; ``inf`` (default)
        = rigid constraint.
    rotational : float or (3,) array
        Stiffness [N·m/rad] of the coupled rotations about local x, y, z; ``inf`` = rigid.
        Entries of released directions must stay ``inf`` (give their stiffness as ``spring``).
    frame : (3, 3) array, optional
        Local joint frame (columns = local axes in global coordinates). Default: from
        ``axis``, else the global axes.
    stiffness_matrix : (6, 6) array, optional
        A weld only: symmetric positive definite stiffness [N/m, N/rad; N·m/m, N·m/rad] of the
        six local directions together (couplings included), in place of ``translational`` and
        ``rotational``.

    Examples
    --------
    >>> Joint(1, 2, "revolute", axis=[0, 0, 1], spring=1000.0)   # 1000 N·m/rad about z
    >>> Joint(3, 4, "weld", translational=1e8, rotational=5e6)   # a compliant bushing
    """

    node_a: int
    node_b: int
    kind: str = "weld"
    axis: np.ndarray | None = field(default=None, kw_only=True)
    spring: float | np.ndarray = field(default=0.0, kw_only=True)
    translational: float | np.ndarray = field(default=np.inf, kw_only=True)
    rotational: float | np.ndarray = field(default=np.inf, kw_only=True)
    frame: np.ndarray | None = field(default=None, kw_only=True)
    stiffness_matrix: np.ndarray | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        for name in ("node_a", "node_b"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
                raise InputError(f"Joint.{name} must be a node index >= 0, got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.node_a == self.node_b:
            raise InputError(f"Joint couples node {self.node_a} to itself; give two nodes")
        if self.kind not in JOINT_KINDS:
            raise InputError(
                f"Joint.kind {self.kind!r} is unknown; valid kinds are {', '.join(JOINT_KINDS)}"
            )
        object.__setattr__(self, "frame", self._resolve_frame())
        trans = _vector3("translational", self.translational)
        rot = _vector3("rotational", self.rotational)
        object.__setattr__(self, "translational", trans)
        object.__setattr__(self, "rotational", rot)
        coupled = np.concatenate([trans, rot])
        released = JOINT_KINDS[self.kind]
        for i in released:
            if np.isfinite(coupled[i]):
                group = "translational" if i < 3 else "rotational"
                raise InputError(
                    f"{group}[{i % 3}] is the direction a {self.kind} joint releases"
                    f" ({_DIRECTION_NAMES[i]}); give its stiffness as spring=..."
                )
        spring = np.asarray(self.spring, dtype=float)
        if self.kind == "weld":
            if np.any(spring != 0):
                raise InputError("a weld releases nothing, so it takes no spring; use"
                                 " translational=/rotational= for finite stiffness")  # fmt: skip
        elif (
            spring.shape not in ((), (len(released),))
            or np.isnan(spring).any()
            or (spring < 0).any()
        ):
            raise InputError(
                f"Joint.spring of a {self.kind} joint must be one number >= 0"
                + (" or three" if len(released) == 3 else "")
                + f" (0 = free, inf = locked), got {self.spring!r}"
            )
        spring = np.broadcast_to(spring, (len(released),)).copy()
        spring.setflags(write=False)
        object.__setattr__(self, "spring", spring)
        if self.stiffness_matrix is not None:
            self._check_matrix()

    def _check_matrix(self) -> None:
        K = np.array(self.stiffness_matrix, dtype=float)
        if self.kind != "weld" or np.isfinite(np.concatenate([self.translational,
                                                             self.rotational])).any():
            raise InputError("Joint.stiffness_matrix couples all six directions of a weld; give "
                             "kind='weld' without translational=/rotational=")
        if K.shape != (6, 6) or not np.all(np.isfinite(K)):
            raise InputError(f"Joint.stiffness_matrix must be a finite 6x6 array, got shape "
                             f"{K.shape}")
        scale = float(np.abs(K).max())
        if scale == 0 or np.abs(K - K.T).max() > 1e-9 * scale:
            raise InputError("Joint.stiffness_matrix must be symmetric and non-zero")
        K = 0.5 * (K + K.T)
        try:
            np.linalg.cholesky(K)
        except np.linalg.LinAlgError:
            raise InputError("Joint.stiffness_matrix must be positive definite") from None
        K.setflags(write=False)
        object.__setattr__(self, "stiffness_matrix", K)

    def _resolve_frame(self) -> np.ndarray:
        frame = None
        if self.frame is not None:
            frame = np.asarray(self.frame, dtype=float)
            if frame.shape != (3, 3) or not np.all(np.isfinite(frame)):
                raise InputError("Joint.frame must be a finite 3x3 rotation matrix")
            if not np.allclose(frame.T @ frame, np.eye(3), atol=1e-9) or np.linalg.det(frame) < 0:
                raise InputError("Joint.frame is not a rotation matrix (orthonormal, det = +1)")
        if self.axis is not None:
            axis = np.asarray(self.axis, dtype=float)
            if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
                raise InputError(f"Joint.axis must be a non-zero 3-vector, got {self.axis!r}")
            axis = axis / np.linalg.norm(axis)
            if frame is None:
                frame = frame_from_axis(axis)
            elif not np.allclose(frame[:, 2], axis, atol=1e-9):
                raise InputError("Joint.axis must equal the third column (local z) of frame")
            axis.setflags(write=False)
            object.__setattr__(self, "axis", axis)
        elif self.kind in ("revolute", "prismatic") and frame is None:
            raise InputError(f"a {self.kind} joint needs axis=(x, y, z) or frame=")
        if frame is None:
            frame = np.eye(3)
        frame = frame.copy()
        frame.setflags(write=False)
        return frame

    @property
    def local_stiffness(self) -> np.ndarray:
        """Stiffness of the six local directions [N/m ×3, N·m/rad ×3]: inf rigid, 0 free
        (with a ``stiffness_matrix``: its diagonal)."""
        if self.stiffness_matrix is not None:
            return np.diag(self.stiffness_matrix).copy()
        k = np.concatenate([self.translational, self.rotational])
        k[list(JOINT_KINDS[self.kind])] = self.spring
        return k

    @property
    def elastic_matrix(self) -> np.ndarray:
        """6×6 stiffness of the elastic directions in the local frame [N/m, N·m/rad]: the
        ``stiffness_matrix``, or ``diag(k)`` with 0 for rigid and free directions."""
        if self.stiffness_matrix is not None:
            return np.array(self.stiffness_matrix)
        k = self.local_stiffness
        return np.diag(np.where(np.isfinite(k), k, 0.0))

    @property
    def transform(self) -> np.ndarray:
        """6×6 block-diagonal ``diag(frame, frame)``: local joint directions → global DOFs."""
        t = np.zeros((6, 6))
        t[:3, :3] = self.frame
        t[3:, 3:] = self.frame
        return t

    def describe(self, index: int | None = None) -> str:
        """Short description, e.g. ``"joint 0 (revolute, nodes 1-2)"``."""
        head = "joint" if index is None else f"joint {index}"
        return f"{head} ({self.kind}, nodes {self.node_a}-{self.node_b})"


def joint_spring_matrices(joints) -> np.ndarray:
    r"""12×12 global stiffness of the elastic (finite, non-zero) directions of each joint.

    :math:`K_c = F_6\,\mathrm{diag}(k)\,F_6^T`, :math:`K = [K_c, -K_c; -K_c, K_c]` on
    ``[u_a; u_b]`` (Gonçalves et al. 2016, eqs. 29 and 32); rigid and free directions give 0.

    Parameters
    ----------
    joints : sequence of Joint

    Returns
    -------
    (n_joints, 12, 12) array
        [N/m, N·m/rad].
    """
    out = np.zeros((len(joints), 12, 12))
    for j, joint in enumerate(joints):
        k = joint.elastic_matrix
        if not k.any():
            continue
        t = joint.transform
        kc = t @ k @ t.T
        out[j, :6, :6] = kc
        out[j, 6:, 6:] = kc
        out[j, :6, 6:] = -kc
        out[j, 6:, :6] = -kc
    return out


def rigid_rows(joint: Joint) -> tuple[np.ndarray, np.ndarray]:
    """Constraint rows of the rigid directions of ``joint``, on ``[u_a; u_b]``.

    Returns
    -------
    rows : (m, 12) array
        ``rows @ [u_a; u_b] = 0`` for the ``m`` rigid local directions.
    directions : (m,) int array
        Which local directions (0..5, ``[tx, ty, tz, rx, ry, rz]``) the rows constrain.
    """
    k = joint.local_stiffness
    directions = np.flatnonzero(np.isinf(k))
    t = joint.transform
    rows = np.hstack([-t.T[directions], t.T[directions]])
    return rows, directions
