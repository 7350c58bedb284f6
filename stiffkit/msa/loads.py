"""Load cases: nodal wrenches and uniform line loads on frame elements."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .beam import consistent_uniform_loads, to_global

__all__ = ["NodalLoad", "UniformLoad", "LoadCase"]


def _index(name: str, value) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
        raise InputError(f"{name} must be an index >= 0, got {value!r}")
    return int(value)


@dataclass(frozen=True, eq=False)
class NodalLoad:
    """A wrench applied at a node (or the same/own wrench at several nodes), global axes.

    Parameters
    ----------
    node : int or sequence of int
        Node index, or indices.
    wrench : (6,) or (k, 6) array
        ``[fx, fy, fz, mx, my, mz]`` [N, N·m] along/about the global axes: one wrench (for
        every node given) or one per node.
    """

    node: int | np.ndarray
    wrench: np.ndarray

    def __post_init__(self) -> None:
        if np.ndim(self.node) == 0:
            object.__setattr__(self, "node", _index("NodalLoad.node", self.node))
        else:
            nodes = np.asarray(self.node)
            if nodes.ndim != 1 or not np.issubdtype(nodes.dtype, np.integer) or (nodes < 0).any():
                raise InputError(f"NodalLoad.node must be node indices >= 0, got {self.node!r}")
            nodes = nodes.astype(np.int64)
            nodes.setflags(write=False)
            object.__setattr__(self, "node", nodes)
        w = np.array(self.wrench, dtype=float)
        k = np.size(self.node)
        ok = w.shape == (6,) or (np.ndim(self.node) == 1 and w.shape == (k, 6))
        if not ok or not np.all(np.isfinite(w)):
            raise InputError(
                "NodalLoad.wrench must be six finite numbers [N, N·m]"
                f" (or one row of six per node), got shape {w.shape}"
            )
        w.setflags(write=False)
        object.__setattr__(self, "wrench", w)


@dataclass(frozen=True, eq=False)
class UniformLoad:
    r"""A uniform force per unit length on one or more frame elements.

    Turned into consistent nodal loads (:math:`wL/2` and :math:`\pm wL^2/12` per end), which
    make the nodal displacements of a uniformly loaded beam exact (Euler–Bernoulli or
    Timoshenko: :func:`~stiffkit.msa.beam.consistent_uniform_loads`).

    Parameters
    ----------
    elements : int or sequence of int
        Element indices.
    force : (3,) array
        Force per unit length [N/m].
    axes : {"global", "local"}
        Whether ``force`` is given along the global axes or the element's local axes.
    """

    elements: np.ndarray
    force: np.ndarray
    axes: str = field(default="global", kw_only=True)

    def __post_init__(self) -> None:
        idx = np.atleast_1d(np.asarray(self.elements))
        if (
            idx.ndim != 1
            or (idx.size and not np.issubdtype(idx.dtype, np.integer))
            or (idx < 0).any()
        ):
            raise InputError(
                f"UniformLoad.elements must be element indices >= 0, got {self.elements!r}"
            )
        idx = idx.astype(np.int64)
        idx.setflags(write=False)
        object.__setattr__(self, "elements", idx)
        w = np.array(self.force, dtype=float)
        if w.shape != (3,) or not np.all(np.isfinite(w)):
            raise InputError(f"UniformLoad.force must be three finite numbers [N/m], got {w!r}")
        w.setflags(write=False)
        object.__setattr__(self, "force", w)
        if self.axes not in ("global", "local"):
            raise InputError(f"UniformLoad.axes must be 'global' or 'local', got {self.axes!r}")


@dataclass(frozen=True, eq=False)
class LoadCase:
    """A set of loads acting together.

    Parameters
    ----------
    nodal : sequence of NodalLoad
        Wrenches at nodes [N, N·m], global axes.
    uniform : sequence of UniformLoad
        Line loads on elements [N/m].
    name : str
        Label of the case.
    """

    nodal: tuple[NodalLoad, ...] = ()
    uniform: tuple[UniformLoad, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        nodal = tuple(self.nodal)
        uniform = tuple(self.uniform)
        if not all(isinstance(n, NodalLoad) for n in nodal):
            raise InputError("LoadCase.nodal must hold NodalLoad objects")
        if not all(isinstance(u, UniformLoad) for u in uniform):
            raise InputError("LoadCase.uniform must hold UniformLoad objects")
        object.__setattr__(self, "nodal", nodal)
        object.__setattr__(self, "uniform", uniform)

    @classmethod
    def at_node(cls, node: int, wrench, name: str = "") -> LoadCase:
        """A single wrench [N, N·m] at ``node``, global axes."""
        return cls(nodal=(NodalLoad(node, wrench),), name=name)


def uniform_local(structure, case: LoadCase) -> np.ndarray:
    """Total uniform load per element in local axes [N/m], shape (n_elements, 3)."""
    n_el = structure.n_elements
    w = np.zeros((n_el, 3))
    for load in case.uniform:
        bad = load.elements[load.elements >= n_el]
        if bad.size:
            raise InputError(
                f"UniformLoad on element {int(bad[0])}: valid element indices are 0..{n_el - 1}"
            )
        idx = load.elements
        if load.axes == "global":
            contrib = structure.rotations[idx] @ load.force
        else:
            contrib = np.broadcast_to(load.force, (idx.size, 3))
        np.add.at(w, idx, contrib)
    return w


def load_vector(structure, case: LoadCase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Global load vector of a case, with the consistent loads of line loads.

    Returns
    -------
    f : (6 * n_nodes,) array
        Nodal loads [N, N·m] including consistent element loads.
    f_nodal : (6 * n_nodes,) array
        The nodal wrenches alone [N, N·m].
    p_local : (n_elements, 12) array
        Consistent end loads of each element in local axes [N, N·m].
    """
    n = structure.n_nodes
    f_nodal = np.zeros((n, 6))
    for load in case.nodal:
        nodes = np.atleast_1d(load.node)
        bad = nodes[nodes >= n]
        if bad.size:
            raise InputError(
                f"NodalLoad.node {int(bad[0])} does not exist; valid node indices are 0..{n - 1}"
            )
        np.add.at(f_nodal, nodes, np.broadcast_to(load.wrench, (nodes.size, 6)))
    f_nodal = f_nodal.reshape(-1)
    w = uniform_local(structure, case)
    p_local = consistent_uniform_loads(structure.lengths, w)
    f = f_nodal.copy()
    if case.uniform:
        p_global = to_global(structure.rotations, p_local)
        conn = structure.elements.connectivity
        dofs = (6 * conn[:, :, None] + np.arange(6)).reshape(-1, 12)
        f += np.bincount(dofs.ravel(), weights=p_global.ravel(), minlength=6 * n)
    return f, f_nodal, p_local
