r"""Compliance of straight beams (pure numpy, no Pinocchio).

A straight Euler–Bernoulli beam of length ``L`` clamped at its start, loaded at its free end,
in local axes (``x`` along the beam, ``y``/``z`` principal axes of the section), 6-vectors
``[δx, δy, δz, θx, θy, θz]`` / ``[Fx, Fy, Fz, Mx, My, Mz]`` at the free end:

.. math::

    C = \begin{bmatrix}
      \frac{L}{EA} & 0 & 0 & 0 & 0 & 0\\
      0 & \frac{L^3}{3EI_z} + \frac{L}{\kappa_y G A} & 0 & 0 & 0 & \frac{L^2}{2EI_z}\\
      0 & 0 & \frac{L^3}{3EI_y} + \frac{L}{\kappa_z G A} & 0 & -\frac{L^2}{2EI_y} & 0\\
      0 & 0 & 0 & \frac{L}{GJ} & 0 & 0\\
      0 & 0 & -\frac{L^2}{2EI_y} & 0 & \frac{L}{EI_y} & 0\\
      0 & \frac{L^2}{2EI_z} & 0 & 0 & 0 & \frac{L}{EI_z}
    \end{bmatrix}

The shear terms ``L/(κGA)`` (Timoshenko) are added only on request. Signs: a force ``Fy`` bends
the beam about ``+z`` (``θz = F L²/2EI_z``); a force ``Fz`` bends it about ``−y``.
"""

from __future__ import annotations

import numpy as np

from .._checks import positive_number
from ..errors import InputError

__all__ = ["cantilever_compliance", "beam_frame_rotation", "default_y_axis", "adjoint",
           "uniform_load_tip"]


def cantilever_compliance(
    length: float, E: float, G: float, A: float, Iy: float, Iz: float, J: float, *,
    shear: tuple[float, float] | None = None,
) -> np.ndarray:
    """6x6 tip compliance of a clamped straight beam in its local axes (see module docstring).

    Parameters
    ----------
    length : float
        Beam length L [m].
    E, G : float
        Young's and shear moduli [Pa].
    A : float
        Area [m²].
    Iy, Iz : float
        Second moments of area about local y and z [m⁴].
    J : float
        Torsion constant [m⁴].
    shear : (κ_y, κ_z) or None
        Timoshenko shear coefficients; None for Euler–Bernoulli.

    Returns
    -------
    ndarray (6, 6)
        [m/N, m/(N·m); rad/N, rad/(N·m)].
    """
    for k, v, unit in (("length", length, "m"), ("E", E, "Pa"), ("G", G, "Pa"), ("A", A, "m²"),
                       ("Iy", Iy, "m⁴"), ("Iz", Iz, "m⁴"), ("J", J, "m⁴")):
        positive_number(f"beam {k}", v, unit)
    L = float(length)
    C = np.zeros((6, 6))
    C[0, 0] = L / (E * A)
    C[1, 1] = L**3 / (3 * E * Iz)
    C[2, 2] = L**3 / (3 * E * Iy)
    C[3, 3] = L / (G * J)
    C[4, 4] = L / (E * Iy)
    C[5, 5] = L / (E * Iz)
    C[1, 5] = C[5, 1] = L**2 / (2 * E * Iz)
    C[2, 4] = C[4, 2] = -(L**2) / (2 * E * Iy)
    if shear is not None:
        ky, kz = shear
        C[1, 1] += L / (ky * G * A)
        C[2, 2] += L / (kz * G * A)
    return C


def uniform_load_tip(length: float, E: float, Iy: float, Iz: float) -> np.ndarray:
    """Tip displacement per unit uniform load of a clamped beam, local axes.

    Returns (6, 3): columns for a distributed force per length along local x, y, z [N/m];
    rows the tip [δx, δy, δz, θx, θy, θz]. Bending: δ = wL⁴/8EI, θ = wL³/6EI; axial: wL²/2EA is
    not included here (needs A; see callers).
    """
    L = float(length)
    out = np.zeros((6, 3))
    out[1, 1] = L**4 / (8 * E * Iz)
    out[5, 1] = L**3 / (6 * E * Iz)
    out[2, 2] = L**4 / (8 * E * Iy)
    out[4, 2] = -(L**3) / (6 * E * Iy)
    return out


#: Components of a unit beam direction closer than this [-] count as equal when the default
#: local y axis is chosen (so that rounding cannot flip the choice).
_TIE = 1e-9


def default_y_axis(direction: np.ndarray) -> np.ndarray:
    """The coordinate axis most normal to ``direction``: the default local y of a beam [-].

    That is the axis of the smallest ``|component|`` of the unit direction; components equal
    to within 1e-9 count as equal and the first axis wins (x before y before z), so a beam
    along z takes x whether its direction reads ``(0, 0, 1)`` or ``(1e-17, 0, 1)``. The
    coordinates are those of the frame the rule refers to (for a link: the link frame).
    """
    d = np.asarray(direction, dtype=float)
    n = np.linalg.norm(d)
    if not n > 1e-12 or not np.isfinite(n):
        raise InputError("a beam needs a positive length")
    a = np.abs(d / n)
    return np.eye(3)[int(np.flatnonzero(a <= a.min() + _TIE)[0])]


def beam_frame_rotation(direction: np.ndarray, y_hint: np.ndarray | None = None) -> np.ndarray:
    """Rotation whose columns are the beam's local x (along ``direction``), y and z axes.

    ``y_hint`` (any vector not parallel to the beam) sets where local y points; by default the
    coordinate axis most normal to the beam (:func:`default_y_axis`) is used.
    """
    d = np.asarray(direction, dtype=float)
    n = np.linalg.norm(d)
    if n < 1e-12:
        raise InputError("a beam needs a positive length")
    x = d / n
    if y_hint is None:
        y_hint = default_y_axis(x)
    y = np.asarray(y_hint, dtype=float) - np.dot(y_hint, x) * x
    ny = np.linalg.norm(y)
    if ny < 1e-9 * np.linalg.norm(y_hint):
        raise InputError(f"y_axis {np.round(np.asarray(y_hint, dtype=float), 6).tolist()} is "
                         f"parallel to the beam axis {np.round(x, 6).tolist()}")
    y /= ny
    z = np.cross(x, y)
    return np.column_stack([x, y, z])


def adjoint(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    r"""Twist transform ``X = [[R, [p]× R], [0, R]]`` (Pinocchio's ``SE3.action``).

    Maps a twist ``[v; ω]`` given in frame B to frame A when ``(R, p)`` is B's placement in A;
    a compliance at B is carried to A as ``X C Xᵀ``.
    """
    px = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    X = np.zeros((6, 6))
    X[:3, :3] = R
    X[:3, 3:] = px @ R
    X[3:, 3:] = R
    return X
