r"""FEA-style meshing of frame structures: every beam cut into N equal elements.

An Euler–Bernoulli frame element is exact at its nodes for end loads, and — with consistent
nodal loads (:class:`~stiffkit.msa.UniformLoad`: :math:`wL/2`, :math:`\pm wL^2/12`) — for a
uniform line load too, so refining a prismatic beam changes no nodal value. What a finer mesh
improves is the field *between* nodes: the element's cubic (Hermite) interpolation
(:func:`element_shape`) is exact for end loads, whose deflection is cubic, while under a uniform
load the true deflection is quartic and the interpolation misses it by
:math:`w h^4 \xi^2 (1-\xi)^2 / 24EI` on an element of length ``h`` — at most
:math:`w h^4 / 384 EI`, falling as :math:`1/N^4`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InputError
from .elements import FrameElements
from .structure import Structure

__all__ = ["subdivide", "element_shape"]


def _counts(divisions, n_elements: int) -> np.ndarray:
    d = np.asarray(divisions)
    if d.ndim == 0:
        d = np.full(n_elements, d)
    ok = (d.shape == (n_elements,) and d.dtype != bool and np.issubdtype(d.dtype, np.integer)
          and bool(np.all(d >= 1)))
    if not ok:
        raise InputError(f"divisions must be a positive integer or one per element "
                         f"({n_elements},), got {divisions!r}")
    return d.astype(np.int64)


def subdivide(structure: Structure, divisions) -> tuple[Structure, list[np.ndarray]]:
    """The structure with frame element ``e`` cut into ``divisions[e]`` equal elements.

    Parameters
    ----------
    structure : Structure
    divisions : int or (n_elements,) int array
        Elements each original element becomes (1 keeps it).

    Returns
    -------
    (Structure, list of ndarray)
        The meshed structure (original nodes keep their indices, new nodes follow them; joints,
        supports and rigid links unchanged; every element property and reference vector
        carried to its pieces) and, per original element, the indices of its pieces in order
        from its node ``a`` to its node ``b``.
    """
    el = structure.elements
    n_el = len(el)
    counts = _counts(divisions, n_el)
    nodes = [np.asarray(structure.nodes)]
    conn = []
    emap = []
    next_node, next_el = structure.n_nodes, 0
    for e in range(n_el):
        a, b = (int(v) for v in el.connectivity[e])
        n = int(counts[e])
        t = np.arange(1, n)[:, None] / n
        xa, xb = structure.nodes[a], structure.nodes[b]
        nodes.append(xa + t * (xb - xa))
        chain = [a, *range(next_node, next_node + n - 1), b]
        next_node += n - 1
        conn += list(zip(chain[:-1], chain[1:], strict=True))
        emap.append(np.arange(next_el, next_el + n))
        next_el += n
    props = {}
    for f in dataclasses.fields(FrameElements):
        if not f.init or f.name == "connectivity":
            continue
        v = getattr(el, f.name)
        props[f.name] = v if v is None or np.ndim(v) == 0 else np.repeat(np.asarray(v), counts,
                                                                          axis=0)
    elements = FrameElements(np.array(conn, dtype=np.int64).reshape(-1, 2), **props)
    meshed = Structure(np.vstack(nodes), elements, joints=structure.joints,
                       supports=structure.supports, rigid_links=structure.rigid_links)
    return meshed, emap


def element_shape(structure: Structure, displacements, element: int, xi) -> np.ndarray:
    """Displacement field of one frame element between its nodes (its FE interpolation).

    Axial displacement and torsion vary linearly, bending deflections are the cubic Hermite
    interpolation of the end deflections and rotations (the Euler–Bernoulli element's shape
    functions), bending rotations their slopes (module docstring for its accuracy).

    Parameters
    ----------
    structure : Structure
    displacements : (n_nodes, 6) array
        Nodal ``[ux, uy, uz, rx, ry, rz]`` [m, rad], global axes (``StaticResult.displacements``).
    element : int
        Element index.
    xi : array (k,)
        Positions along the element as fractions of its length, 0 at node ``a``.

    Returns
    -------
    (k, 6) array
        ``[ux, uy, uz, rx, ry, rz]`` [m, rad] at those points, global axes.
    """
    n_el = structure.n_elements
    if isinstance(element, bool) or not isinstance(element, (int, np.integer)) \
            or not 0 <= element < n_el:
        raise InputError(f"element {element!r} does not exist; valid indices are 0..{n_el - 1}")
    u = np.asarray(displacements, dtype=float)
    if u.shape != (structure.n_nodes, 6):
        raise InputError(f"displacements must be ({structure.n_nodes}, 6), got {u.shape}")
    xi = np.asarray(xi, dtype=float).reshape(-1)
    a, b = structure.elements.connectivity[element]
    R, h = structure.rotations[element], float(structure.lengths[element])
    ta, ra = R @ u[a, :3], R @ u[a, 3:]
    tb, rb = R @ u[b, :3], R @ u[b, 3:]
    n1, n2 = 1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3)
    n3, n4 = 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)
    d1, d2 = (-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2  # their slopes d/dx
    d3, d4 = (6 * xi - 6 * xi**2) / h, 3 * xi**2 - 2 * xi
    local = np.empty((xi.size, 6))
    local[:, 0] = (1 - xi) * ta[0] + xi * tb[0]
    local[:, 1] = n1 * ta[1] + n2 * ra[2] + n3 * tb[1] + n4 * rb[2]      # v, θz = dv/dx
    local[:, 2] = n1 * ta[2] - n2 * ra[1] + n3 * tb[2] - n4 * rb[1]      # w, θy = −dw/dx
    local[:, 3] = (1 - xi) * ra[0] + xi * rb[0]
    local[:, 4] = -(d1 * ta[2] - d2 * ra[1] + d3 * tb[2] - d4 * rb[1])
    local[:, 5] = d1 * ta[1] + d2 * ra[2] + d3 * tb[1] + d4 * rb[2]
    return np.hstack([local[:, :3] @ R, local[:, 3:] @ R])
