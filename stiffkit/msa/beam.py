r"""Vectorised math of 3D frame elements (plain arrays, no model objects): Euler–Bernoulli,
or Timoshenko where shear areas are given.

Local axes of an element from node ``a`` to node ``b``: ``x`` along the element
(:math:`e_x = (x_b - x_a)/L`), ``z = normalise(e_x × r)`` and ``y = z × x``, with ``r`` the
reference vector, so that ``r`` lies in the local x–y plane on the side of +y. Bending in the
local x–y plane uses :math:`I_z`, bending in the x–z plane uses :math:`I_y`.

End DOFs of an element, local or global: ``[ux, uy, uz, rx, ry, rz]`` at ``a`` then at ``b``.
A rotation ``R`` (rows = local axes in global coordinates) maps global to local components,
:math:`u_{local} = R\,u_{global}`, and the 12×12 element matrix rotates as
:math:`K_g = T^T K_l T` with :math:`T = \mathrm{diag}(R, R, R, R)`.

Shear deformation (Timoshenko; Przemieniecki 1968, *Theory of Matrix Structural Analysis*
§5.6): with shear areas :math:`A_{sy} = \kappa_y A`, :math:`A_{sz} = \kappa_z A` and

.. math:: \Phi_y = \frac{12 E I_z}{G A_{sy} L^2},\qquad \Phi_z = \frac{12 E I_y}{G A_{sz} L^2},

bending in the x–y plane (shear along y) uses :math:`12EI_z/((1+\Phi_y)L^3)`,
:math:`6EI_z/((1+\Phi_y)L^2)`, :math:`(4+\Phi_y)EI_z/((1+\Phi_y)L)` and
:math:`(2-\Phi_y)EI_z/((1+\Phi_y)L)`, and the x–z plane the same with :math:`I_y, \Phi_z`.
These are the exact end stiffnesses of a Timoshenko beam: a cantilever's tip deflects
:math:`FL^3/3EI + FL/(\kappa G A)`. :math:`\Phi = 0` (no shear areas, or infinite ones) is
Euler–Bernoulli, and costs nothing extra.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "element_axes",
    "local_stiffness",
    "local_end_forces",
    "rotate_to_global",
    "global_stiffness",
    "coefficient_table",
    "consistent_uniform_loads",
    "to_local",
    "to_global",
]


def element_axes(x_a, x_b, reference):
    """Lengths and rotations of frame elements.

    Parameters
    ----------
    x_a, x_b : (n, 3) array
        Coordinates [m] of the first and second node of each element.
    reference : (n, 3) array
        Reference vectors [-] giving the local y direction (any length, not parallel to the
        element).

    Returns
    -------
    length : (n,) array
        Element lengths [m].
    rotation : (n, 3, 3) array
        ``rotation[e]`` has rows ``e_x, e_y, e_z`` (local axes in global coordinates).
    sin_ref : (n,) array
        Sine of the angle between element axis and reference vector [-] (0: parallel).
    """
    # component by component with the elements along the last axis (np.cross and
    # np.linalg.norm on (n, 3) arrays cost 6x more for a thousand elements)
    d = (np.asarray(x_b, float) - np.asarray(x_a, float)).T
    r = np.asarray(reference, float).T
    length = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    axes = np.empty((3, 3, d.shape[1]))  # [axis, component, element]
    ex, ey, ez = axes
    with np.errstate(invalid="ignore", divide="ignore"):
        np.divide(d, length, out=ex)
        r = r / np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        _cross(ex, r, out=ez)
        sin_ref = np.sqrt(ez[0] * ez[0] + ez[1] * ez[1] + ez[2] * ez[2])
        ez /= sin_ref
    _cross(ez, ex, out=ey)
    return length, np.ascontiguousarray(axes.transpose(2, 0, 1)), sin_ref


def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a × b`` for (3, n) arrays of vectors stored by component."""
    np.subtract(a[1] * b[2], a[2] * b[1], out=out[0])
    np.subtract(a[2] * b[0], a[0] * b[2], out=out[1])
    np.subtract(a[0] * b[1], a[1] * b[0], out=out[2])


def local_stiffness(length, E, G, A, Iy, Iz, J, *, Ay=None, Az=None):
    r"""12×12 local stiffness matrices of frame elements (Euler–Bernoulli, or Timoshenko with
    shear areas ``Ay``, ``Az``; module docstring).

    Parameters
    ----------
    length : (n,) array
        Element lengths [m].
    E, G : (n,) array
        Young's and shear moduli [Pa].
    A : (n,) array
        Cross-section areas [m²].
    Iy, Iz : (n,) array
        Second moments of area about the local y and z axes [m⁴].
    J : (n,) array
        Torsion constants [m⁴].
    Ay, Az : (n,) array, optional
        Shear areas ``κ_y A``, ``κ_z A`` [m²] for shear along local y and z; ``inf`` or None:
        no shear deformation.

    Returns
    -------
    (n, 12, 12) array
        Local stiffness [N/m, N/rad, N·m/m, N·m/rad]; for example ``k[1, 1] = 12 E Iz / L³``,
        ``k[0, 0] = E A / L``, ``k[3, 3] = G J / L``.
    """
    values = coefficient_table(length, E, G, A, Iy, Iz, J, Ay=Ay, Az=Az)
    # one contiguous gather writes all 144 entries (faster than 54 strided writes)
    return np.take(values, _GATHER, axis=1).reshape(-1, 12, 12)


def coefficient_table(length, E, G, A, Iy, Iz, J, *, Ay=None, Az=None) -> np.ndarray:
    r"""The stiffness coefficients of each element, ``(n, 21)``: column 0 is 0, then each of
    :math:`EA/L, GJ/L, 12EI_z/L^3, 6EI_z/L^2, 4EI_z/L, 2EI_z/L` and the same with
    :math:`I_y` as ``+value, -value`` [N/m, N·m/rad, N/m, N, N·m, N·m, ...] (with shear areas,
    the Timoshenko coefficients of the module docstring); the entries of
    :func:`local_stiffness` and :func:`global_stiffness` are gathered from it.

    Parameters
    ----------
    length, E, G, A, Iy, Iz, J, Ay, Az : (n,) arrays
        As in :func:`local_stiffness` [m, Pa, Pa, m², m⁴, m⁴, m⁴, m², m²].
    """
    L = np.asarray(length, float)
    ea = E * A / L
    gj = G * J / L
    z3, z2, z1, z0 = _bending(L, E, Iz, G, Ay)
    y3, y2, y1, y0 = _bending(L, E, Iy, G, Az)
    values = np.zeros((L.shape[0], 1 + 2 * len(_COEFFICIENTS)))  # column 0 stays 0
    for c, v in enumerate((ea, gj, z3, z2, z1, z0, y3, y2, y1, y0)):
        values[:, 1 + 2 * c] = v
        values[:, 2 + 2 * c] = -v
    return values


def _bending(L, E, inertia, G, shear_area):
    """``12EI/L³, 6EI/L², 4EI/L, 2EI/L`` of one bending plane, with the Timoshenko factor
    ``Φ = 12 EI / (G A_s L²)`` where a shear area ``A_s`` is given (module docstring)."""
    if shear_area is None:
        return (12 * E * inertia / L**3, 6 * E * inertia / L**2, 4 * E * inertia / L,
                2 * E * inertia / L)
    phi = 12 * E * inertia / (G * np.asarray(shear_area, float) * L**2)  # A_s = inf: Φ = 0
    f = E * inertia / (L * (1 + phi))
    return 12 * f / L**2, 6 * f / L, (4 + phi) * f, (2 - phi) * f


def _column(name: str) -> int:
    """Column of ``coefficient_table`` for a coefficient name, ``"-"`` for its negative."""
    if name == "0":
        return 0
    return 1 + 2 * _COEFFICIENTS.index(name.lstrip("-")) + name.startswith("-")


_COEFFICIENTS = ("ea", "gj", "z3", "z2", "z1", "z0", "y3", "y2", "y1", "y0")
_UPPER = (
    (0, 0, "ea"), (0, 6, "-ea"), (6, 6, "ea"),
    (3, 3, "gj"), (3, 9, "-gj"), (9, 9, "gj"),
    # bending in the local x-y plane: uy, rz
    (1, 1, "z3"), (1, 5, "z2"), (1, 7, "-z3"), (1, 11, "z2"),
    (5, 5, "z1"), (5, 7, "-z2"), (5, 11, "z0"),
    (7, 7, "z3"), (7, 11, "-z2"), (11, 11, "z1"),
    # bending in the local x-z plane: uz, ry (ry = -duz/dx flips the coupling signs)
    (2, 2, "y3"), (2, 4, "-y2"), (2, 8, "-y3"), (2, 10, "-y2"),
    (4, 4, "y1"), (4, 8, "y2"), (4, 10, "y0"),
    (8, 8, "y3"), (8, 10, "y2"), (10, 10, "y1"),
)  # fmt: skip


def _gather_index() -> np.ndarray:
    """Column of the coefficient table (+value, -value pairs) for each of the 144 entries."""
    index = np.zeros(144, dtype=np.intp)
    for i, j, name in _UPPER:
        index[12 * i + j] = index[12 * j + i] = _column(name)
    return index


_GATHER = _gather_index()


def local_end_forces(u_local, length, E, G, A, Iy, Iz, J, *, Ay=None, Az=None):
    r"""End forces :math:`q = K_l u_l` of frame elements, without forming :math:`K_l`.

    Parameters
    ----------
    u_local : (n, 12) array
        End displacements in local axes [m, rad], ends ``a`` then ``b``.
    length, E, G, A, Iy, Iz, J, Ay, Az : (n,) arrays
        As in :func:`local_stiffness` [m, Pa, Pa, m², m⁴, m⁴, m⁴, m², m²].

    Returns
    -------
    (n, 12) array
        ``K_l u_l`` [N, N·m] in local axes, identical to ``local_stiffness(...) @ u_local``.
    """
    L = np.asarray(length, float)
    u = np.asarray(u_local, float)
    q = np.empty_like(u)
    q[:, 0] = E * A / L * (u[:, 0] - u[:, 6])
    q[:, 6] = -q[:, 0]
    q[:, 3] = G * J / L * (u[:, 3] - u[:, 9])
    q[:, 9] = -q[:, 3]
    k3, k2, k1, k0 = _bending(L, E, Iz, G, Ay)  # local x-y plane: uy (1, 7), rz (5, 11)
    dv = u[:, 1] - u[:, 7]
    q[:, 1] = k3 * dv + k2 * (u[:, 5] + u[:, 11])
    q[:, 7] = -q[:, 1]
    q[:, 5] = k2 * dv + (k1 * u[:, 5] + k0 * u[:, 11])
    q[:, 11] = k2 * dv + (k0 * u[:, 5] + k1 * u[:, 11])
    k3, k2, k1, k0 = _bending(L, E, Iy, G, Az)  # local x-z plane: uz (2, 8), ry (4, 10)
    dw = u[:, 2] - u[:, 8]
    q[:, 2] = k3 * dw - k2 * (u[:, 4] + u[:, 10])
    q[:, 8] = -q[:, 2]
    q[:, 4] = -k2 * dw + (k1 * u[:, 4] + k0 * u[:, 10])
    q[:, 10] = -k2 * dw + (k0 * u[:, 4] + k1 * u[:, 10])
    return q


def rotate_to_global(k_local, rotation):
    r"""Rotate 12×12 element matrices to global axes, :math:`K_g = T^T K_l T`.

    Parameters
    ----------
    k_local : (n, 12, 12) array
        Matrices in local axes [N/m, N/rad, N·m/rad].
    rotation : (n, 3, 3) array
        Rows = local axes in global coordinates.

    Returns
    -------
    (n, 12, 12) array
        The same matrices in global axes.
    """
    n = k_local.shape[0]
    # K_l T: every 3-column block times R, as one (n, 48, 3) @ (n, 3, 3) batched matmul
    kt = np.matmul(k_local.reshape(n, 48, 3), rotation).reshape(n, 4, 3, 12)
    # Tᵀ (K_l T): Rᵀ times every 3-row block
    return np.matmul(np.swapaxes(rotation, 1, 2)[:, None], kt).reshape(n, 12, 12)


def _global_gather() -> np.ndarray:
    """Column of the block table of :func:`global_stiffness` for each of the 144 entries.

    Table blocks (3×3, row-major): 0 ``Ktt``, 1 ``-Ktt``, 2 ``Ktr``, 3 ``-Ktr``, 4 ``Krr``,
    5 ``Krr'``; the 4×4 grid of end blocks (``a`` translations, ``a`` rotations, ``b``
    translations, ``b`` rotations) reads them directly or transposed (``t``).
    """
    grid = (
        ((0, 0), (2, 0), (1, 0), (2, 0)),
        ((2, 1), (4, 0), (3, 1), (5, 0)),
        ((1, 0), (3, 0), (0, 0), (3, 0)),
        ((2, 1), (5, 0), (3, 1), (4, 0)),
    )
    index = np.empty((12, 12), dtype=np.intp)
    for bi, row in enumerate(grid):
        for bj, (block, transposed) in enumerate(row):
            i, j = np.meshgrid(np.arange(3), np.arange(3), indexing="ij")
            index[3 * bi + i, 3 * bj + j] = 9 * block + (3 * j + i if transposed else 3 * i + j)
    return index.reshape(-1)


_GLOBAL_GATHER = _global_gather()


def global_stiffness(length, E, G, A, Iy, Iz, J, rotation, entries=None, *, Ay=None, Az=None):
    r"""Global 12×12 stiffness of frame elements in closed form,
    :math:`K_g = T^T K_l T` without the 12×12 products.

    With the local axes :math:`e_1, e_2, e_3` (rows of ``rotation``) and
    :math:`P_k = e_k e_k^T`, every 3×3 block of :math:`K_g` is one of

    .. math::
        K_{tt} = \tfrac{EA}{L} P_1 + \tfrac{12EI_z}{L^3} P_2 + \tfrac{12EI_y}{L^3} P_3,\quad
        K_{tr} = \tfrac{6EI_z}{L^2} e_2 e_3^T - \tfrac{6EI_y}{L^2} e_3 e_2^T,

        K_{rr} = \tfrac{GJ}{L} P_1 + \tfrac{4EI_y}{L} P_2 + \tfrac{4EI_z}{L} P_3,\quad
        K_{rr'} = -\tfrac{GJ}{L} P_1 + \tfrac{2EI_y}{L} P_2 + \tfrac{2EI_z}{L} P_3,

    their negatives or transposes (``R^T M R = Σ M_{ij} e_i e_j^T`` for each local block
    ``M`` of :func:`local_stiffness`; with shear areas the bending coefficients are the
    Timoshenko ones, same blocks); a 3× faster route to the same matrices as
    ``rotate_to_global(local_stiffness(...), rotation)`` (tested equal to round-off).

    Parameters
    ----------
    length, E, G, A, Iy, Iz, J : (n,) arrays
        As in :func:`local_stiffness` [m, Pa, Pa, m², m⁴, m⁴, m⁴].
    rotation : (n, 3, 3) array
        Rows = local axes in global coordinates.
    entries : (m,) int array, optional
        Flat indices ``12 i + j`` of the entries wanted (default: all 144).
    Ay, Az : (n,) arrays, optional
        Shear areas [m²] (:func:`local_stiffness`).

    Returns
    -------
    (n, 144) or (n, m) array
        Row-major flattened global matrices (or the ``entries`` asked for)
        [N/m, N/rad, N·m/m, N·m/rad].
    """
    table = coefficient_table(length, E, G, A, Iy, Iz, J, Ay=Ay, Az=Az)
    return global_from_table(table, rotation, entries)


#: The six 3×3 blocks of :func:`global_stiffness` as combinations of ``P_1, P_2, P_3,
#: e_2 e_3ᵀ, e_3 e_2ᵀ``, as columns of :func:`coefficient_table`.
_BLOCKS = (
    ("ea", "z3", "y3", "0", "0"),  # Ktt
    ("-ea", "-z3", "-y3", "0", "0"),  # -Ktt
    ("0", "0", "0", "z2", "-y2"),  # Ktr
    ("0", "0", "0", "-z2", "y2"),  # -Ktr
    ("gj", "y1", "z1", "0", "0"),  # Krr
    ("-gj", "y0", "z0", "0", "0"),  # Krr'
)
_BLOCK_COLUMNS = np.array([[_column(c) for c in row] for row in _BLOCKS]).reshape(-1)
_AXIS_A, _AXIS_B = np.array([0, 1, 2, 1, 2]), np.array([0, 1, 2, 2, 1])


def global_from_table(table: np.ndarray, rotation, entries=None) -> np.ndarray:
    """:func:`global_stiffness` from the elements' :func:`coefficient_table` (computed once
    for all elements when the matrices are made a chunk at a time)."""
    R = np.asarray(rotation, float)
    n = R.shape[0]
    # the five products e_a e_bᵀ (P_1, P_2, P_3, e_2 e_3ᵀ, e_3 e_2ᵀ), row-major, formed with
    # the elements along the last axis (long inner loops: 4x faster than (n, 5, 3, 3)
    # broadcasting), and the six blocks as one batched (6 × 5) @ (5 × 9) product
    axes = np.ascontiguousarray(R.reshape(n, 9).T).reshape(3, 3, n)
    outer = axes[_AXIS_A][:, :, None, :] * axes[_AXIS_B][:, None, :, :]
    basis = np.ascontiguousarray(outer.reshape(45, n).T).reshape(n, 5, 9)
    del outer
    coef = np.take(table, _BLOCK_COLUMNS, axis=1).reshape(n, 6, 5)
    blocks = np.matmul(coef, basis)
    index = _GLOBAL_GATHER if entries is None else _GLOBAL_GATHER[np.asarray(entries)]
    return np.take(blocks.reshape(n, 54), index, axis=1)  # one contiguous gather


def consistent_uniform_loads(length, w_local):
    r"""Consistent nodal loads of a uniform line load in local axes (exact for cubic beams).

    The same for Timoshenko elements: the fixed-end forces of a uniform load do not depend on
    shear deformation (by symmetry the end shears are :math:`wL/2`, and :math:`\theta(0) =
    \theta(L) = 0` with :math:`\theta' = M/EI` gives :math:`\int_0^L M\,dx = 0`, hence
    :math:`wL^2/12`), so the nodal displacements stay exact.

    Axial: :math:`w_x L/2` at both ends. Transverse :math:`w_y`: forces :math:`w_y L/2` and
    moments :math:`\pm w_y L^2/12` about z; transverse :math:`w_z`: forces :math:`w_z L/2` and
    moments :math:`\mp w_z L^2/12` about y. Torsional line moments are not modelled.

    Parameters
    ----------
    length : (n,) array
        Element lengths [m].
    w_local : (n, 3) array
        Load per unit length in local axes [N/m].

    Returns
    -------
    (n, 12) array
        Equivalent end loads in local axes [N, N·m], ends ``a`` then ``b``.
    """
    L = np.asarray(length, float)
    w = np.asarray(w_local, float)
    p = np.zeros((L.shape[0], 12))
    half = 0.5 * L[:, None] * w
    p[:, 0:3] = half
    p[:, 6:9] = half
    m = L**2 / 12.0
    p[:, 5] = w[:, 1] * m
    p[:, 11] = -w[:, 1] * m
    p[:, 4] = -w[:, 2] * m
    p[:, 10] = w[:, 2] * m
    return p


def to_local(rotation, v_global):
    """Rotate (n, 12) global end vectors to local axes (three-vector blocks, ``R v``)."""
    v = np.asarray(v_global, float).reshape(-1, 4, 3)
    return np.matmul(v, np.swapaxes(rotation, 1, 2)).reshape(-1, 12)  # (R v)ᵀ = vᵀ Rᵀ


def to_global(rotation, v_local):
    """Rotate (n, 12) local end vectors to global axes (three-vector blocks, ``Rᵀ v``)."""
    v = np.asarray(v_local, float).reshape(-1, 4, 3)
    return np.matmul(v, rotation).reshape(-1, 12)  # (Rᵀ v)ᵀ = vᵀ R
