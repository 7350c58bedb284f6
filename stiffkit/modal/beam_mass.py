r"""Mass matrices of straight uniform beam elements (plain numpy, no Pinocchio).

Local axes as :mod:`stiffkit.msa.beam`: ``x`` along the element, ``y``/``z`` the section's
principal axes; end DOFs ``[ux, uy, uz, rx, ry, rz]`` at node ``a`` then at node ``b``; bending
in the x–y plane (``uy``, ``rz``) uses :math:`I_z`, in the x–z plane (``uz``, ``ry``, with
:math:`\theta_y = -w'`) uses :math:`I_y`. With :math:`m = \rho A L`:

consistent (Przemieniecki 1968, *Theory of Matrix Structural Analysis*, §11)
    the kinetic energy of the element's own displacement field: linear axial and torsional
    fields (:math:`\frac{m}{6}[2, 1; 1, 2]` and :math:`\frac{\rho I_p L}{6}[2, 1; 1, 2]`,
    :math:`I_p = I_y + I_z`), cubic Hermite bending (:math:`\frac{m}{420}[156, 22L, 54, -13L;
    \ldots]`), and with ``rotary`` the section's rotary inertia
    :math:`\frac{\rho I}{30 L}[36, 3L, -36, 3L; \ldots]`; for a Timoshenko element the
    shear-deformable shape functions (shear parameter Φ) instead of Hermite's;
lumped
    half of the element at each node: :math:`m/2` in each translation, :math:`\rho I_p L/2`
    about the axis and, with ``rotary``, :math:`\rho I_z L/2`, :math:`\rho I_y L/2` about z, y.

Rotary inertia belongs to Timoshenko's theory (with shear deformation); Euler–Bernoulli beams
leave it out. Either matrix converges to the continuous beam as elements are added (consistent
from above, lumped from below for bending).
"""

from __future__ import annotations

import numpy as np

__all__ = ["beam_mass_matrix", "segment_inertia", "BEAM_MASS_KINDS"]

BEAM_MASS_KINDS = ("consistent", "lumped")


def _bending(L: float, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Translational and rotary blocks for (v1, θz1, v2, θz2), per unit ρA and ρI, of an
    element with shear parameter ``Φ = 12 E I / (κ G A L²)`` (0: Euler–Bernoulli)."""
    f = phi
    t11 = 13 / 35 + 7 * f / 10 + f * f / 3
    t12 = (11 / 210 + 11 * f / 120 + f * f / 24) * L
    t13 = 9 / 70 + 3 * f / 10 + f * f / 6
    t14 = -(13 / 420 + 3 * f / 40 + f * f / 24) * L
    t22 = (1 / 105 + f / 60 + f * f / 120) * L * L
    t24 = -(1 / 140 + f / 60 + f * f / 120) * L * L
    trans = np.array([[t11, t12, t13, t14],
                      [t12, t22, -t14, t24],
                      [t13, -t14, t11, -t12],
                      [t14, t24, -t12, t22]]) * (L / (1 + f) ** 2)
    r12 = (1 / 10 - f / 2) * L
    r22 = (2 / 15 + f / 6 + f * f / 3) * L * L
    r24 = -(1 / 30 + f / 6 - f * f / 6) * L * L
    rot = np.array([[6 / 5, r12, -6 / 5, r12],
                    [r12, r22, -r12, r24],
                    [-6 / 5, -r12, 6 / 5, -r12],
                    [r12, r24, -r12, r22]]) / ((1 + f) ** 2 * L)
    return trans, rot


def beam_mass_matrix(length: float, density: float, A: float, Iy: float, Iz: float, *,
                     kind: str = "consistent", rotary: bool = False,
                     shear: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """12x12 local mass matrix of a uniform beam element (see the module docstring).

    Parameters
    ----------
    length : float
        Element length ``L`` [m].
    density : float
        Material density ρ [kg/m³].
    A, Iy, Iz : float
        Section area [m²] and second moments of area about local y and z [m⁴].
    kind : {"consistent", "lumped"}
    rotary : bool
        Include the rotary inertia of the section in bending (Timoshenko beams).
    shear : (Φ_y, Φ_z)
        Shear parameters ``Φ_y = 12 E I_z / (κ_y G A L²)`` (bending in x–y) and
        ``Φ_z = 12 E I_y / (κ_z G A L²)`` (x–z) of a Timoshenko element: the consistent matrix
        is then the one of the shear-deformable element's own (interdependent) shape
        functions, Przemieniecki (1968) §11.4 — with Hermite cubics instead, a Timoshenko
        beam's frequencies converge to a wrong limit. 0 for Euler–Bernoulli.

    Returns
    -------
    ndarray (12, 12)
        [kg, kg·m; kg·m, kg·m²], DOFs ``[ux, uy, uz, rx, ry, rz]`` at ``a`` then ``b``.
    """
    L, rho = float(length), float(density)
    m, Ip = rho * A * L, Iy + Iz
    M = np.zeros((12, 12))
    if kind == "lumped":
        d = np.array([m / 2] * 3 + [rho * Ip * L / 2,
                                    rho * Iy * L / 2 if rotary else 0.0,
                                    rho * Iz * L / 2 if rotary else 0.0])
        M[np.arange(12), np.arange(12)] = np.concatenate([d, d])
        return M
    if kind != "consistent":  # pragma: no cover - checked by the caller
        raise ValueError(kind)
    pair = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for dof, scale in ((0, m), (3, rho * Ip * L)):
        M[np.ix_([dof, dof + 6], [dof, dof + 6])] = scale * pair
    trans, rot = _bending(L, float(shear[0]))
    M[np.ix_([1, 5, 7, 11], [1, 5, 7, 11])] = rho * A * trans + (rho * Iz * rot if rotary
                                                                 else 0.0)
    # x–z plane: θy = −w', so the coupling terms change sign
    trans, rot = _bending(L, float(shear[1]))
    s = np.diag([1.0, -1.0, 1.0, -1.0])
    M[np.ix_([2, 4, 8, 10], [2, 4, 8, 10])] = s @ (rho * A * trans + (
        rho * Iy * rot if rotary else 0.0)) @ s
    return M


def segment_inertia(length: float, density: float, A: float, Iy: float,
                    Iz: float) -> tuple[float, np.ndarray]:
    """Mass [kg] and rotational inertia about the centroid in local axes [kg·m²] of a rigid
    uniform straight beam: ``m = ρ A L``, ``diag(ρ I_p L, m L²/12 + ρ I_y L, m L²/12 + ρ I_z L)``.
    """
    L, rho = float(length), float(density)
    m = rho * A * L
    return m, np.diag([rho * (Iy + Iz) * L, m * L * L / 12 + rho * Iy * L,
                       m * L * L / 12 + rho * Iz * L])
