"""A group of 3D frame elements (Euler–Bernoulli, or Timoshenko with shear areas), stored as
arrays (one row an element)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from ..errors import InputError

__all__ = ["FrameElements"]

_PROPERTIES = ("E", "G", "A", "Iy", "Iz", "J")
_SHEAR = ("Ay", "Az")
_UNITS = {"E": "Pa", "G": "Pa", "A": "m²", "Iy": "m⁴", "Iz": "m⁴", "J": "m⁴", "Ay": "m²",
          "Az": "m²"}


def _per_element(name: str, value, n: int, *, allow_inf: bool = False) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"FrameElements.{name} must be a number or {n} numbers") from exc
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise InputError(
            f"FrameElements.{name} has shape {a.shape}; give one number or one per element ({n},)"
        )
    bad = ~((np.isfinite(a) | (allow_inf & (a == np.inf))) & (a > 0))
    if bad.any():
        e = int(np.flatnonzero(bad)[0])
        allowed = "> 0 (inf: no shear deformation)" if allow_inf else "finite and > 0"
        raise InputError(
            f"FrameElements.{name} [{_UNITS[name]}] of element {e} is {float(a[e])!r};"
            f" it must be {allowed}"
        )
    return readonly(a, None)


@dataclass(frozen=True, eq=False)
class FrameElements:
    r"""Straight, uniform 3D frame elements (beams), one row per element.

    Each element joins two nodes rigidly in all six DOFs; its 12×12 local stiffness uses
    :math:`EA/L` (axial), :math:`GJ/L` (torsion), :math:`12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L`
    (bending about local z with :math:`I_z`, about local y with :math:`I_y`; Euler–Bernoulli),
    or with shear areas the Timoshenko coefficients of :mod:`stiffkit.msa.beam`.

    Parameters
    ----------
    connectivity : (n, 2) int array
        Node indices ``(a, b)`` of each element; local x points from ``a`` to ``b``.
    E : float or (n,) array
        Young's modulus [Pa].
    G : float or (n,) array
        Shear modulus [Pa].
    A : float or (n,) array
        Cross-section area [m²].
    Iy, Iz : float or (n,) array
        Second moments of area about the local y and local z axes [m⁴].
    J : float or (n,) array
        Torsion constant [m⁴] (polar moment ``Iy + Iz`` for a circle).
    reference : (3,) or (n, 3) array, optional
        Vector [-] that lies in the local x–y plane and points to the local +y side (any
        length, not parallel to the element). Default: global z, or global y for elements
        nearly parallel to z (``|e_x · z| > 0.999``), the choice is made when the structure is
        built.
    Ay, Az : float or (n,) array, optional
        Shear areas ``κ_y A``, ``κ_z A`` [m²] for shear along local y and local z (Timoshenko
        shear deformation, e.g. from :meth:`stiffkit.core.sections.Section.shear_coefficients`);
        ``inf`` for an element without shear deformation. Default None: every element
        Euler–Bernoulli.

    Examples
    --------
    >>> d = 0.005  # a 5 mm steel rod [m]
    >>> I = np.pi * d**4 / 64
    >>> rods = FrameElements([[0, 1], [1, 2]], E=2e11, G=7.7e10, A=np.pi * d**2 / 4,
    ...                      Iy=I, Iz=I, J=2 * I)
    """

    connectivity: np.ndarray
    E: np.ndarray
    G: np.ndarray
    A: np.ndarray
    Iy: np.ndarray
    Iz: np.ndarray
    J: np.ndarray
    reference: np.ndarray | None = field(default=None, kw_only=True)
    Ay: np.ndarray | None = field(default=None, kw_only=True)
    Az: np.ndarray | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        try:
            conn = np.asarray(self.connectivity)
            if conn.size == 0:
                conn = conn.reshape(0, 2)
        except (TypeError, ValueError) as exc:
            raise InputError("FrameElements.connectivity must be an (n, 2) integer array") from exc
        if conn.ndim != 2 or conn.shape[1] != 2:
            raise InputError(
                f"FrameElements.connectivity has shape {conn.shape}; expected (n_elements, 2)"
            )
        if conn.size and not np.issubdtype(conn.dtype, np.integer):
            if not np.all(np.equal(np.mod(conn, 1), 0)):
                raise InputError("FrameElements.connectivity must hold integer node indices")
        conn = conn.astype(np.int64)
        same = np.flatnonzero(conn[:, 0] == conn[:, 1])
        if same.size:
            e = int(same[0])
            raise InputError(
                f"element {e} connects node {conn[e, 0]} to itself; an element needs two"
                " different nodes"
            )
        n = conn.shape[0]
        object.__setattr__(self, "connectivity", readonly(conn, None))
        for name in _PROPERTIES:
            object.__setattr__(self, name, _per_element(name, getattr(self, name), n))
        if (self.Ay is None) != (self.Az is None):
            raise InputError("FrameElements: give both shear areas Ay and Az, or neither")
        if self.Ay is not None:
            for name in _SHEAR:
                value = _per_element(name, getattr(self, name), n, allow_inf=True)
                object.__setattr__(self, name, value)
        if self.reference is not None:
            ref = np.asarray(self.reference, dtype=float)
            if ref.shape == (3,):
                ref = np.broadcast_to(ref, (n, 3))
            if ref.shape != (n, 3) or not np.all(np.isfinite(ref)):
                raise InputError(
                    f"FrameElements.reference has shape {np.shape(self.reference)}; give one"
                    f" finite 3-vector or one per element ({n}, 3)"
                )
            norm = np.linalg.norm(ref, axis=1)
            zero = np.flatnonzero(norm == 0)
            if zero.size:
                raise InputError(
                    f"FrameElements.reference of element {int(zero[0])} is the zero vector; give"
                    " a direction in the local x-y plane"
                )
            object.__setattr__(self, "reference", readonly(ref, None))

    def __len__(self) -> int:
        return int(self.connectivity.shape[0])

    @property
    def shear(self) -> bool:
        """True when the group has shear areas (Timoshenko elements)."""
        return self.Ay is not None

    @classmethod
    def empty(cls) -> FrameElements:
        """A group with no elements (for structures made of joints and supports only)."""
        z = np.zeros(0)
        return cls(np.zeros((0, 2), dtype=np.int64), E=z, G=z, A=z, Iy=z, Iz=z, J=z)

    @classmethod
    def concatenate(cls, groups) -> FrameElements:
        """Join several groups into one; element ``i`` of group ``k`` keeps the relative order.

        Parameters
        ----------
        groups : sequence of FrameElements
            Groups to join. A group without ``reference`` uses the default rule per element,
            encoded here as NaN rows that :class:`Structure` resolves.

        Returns
        -------
        FrameElements
            One group with all elements, in order.
        """
        groups = list(groups)
        if not groups:
            return cls.empty()
        conn = np.concatenate([g.connectivity for g in groups])
        props = {p: np.concatenate([getattr(g, p) for g in groups]) for p in _PROPERTIES}
        if any(g.shear for g in groups):  # Euler–Bernoulli groups: infinite shear areas
            props.update({p: np.concatenate([getattr(g, p) if g.shear else np.full(len(g), np.inf)
                                             for g in groups]) for p in _SHEAR})
        if all(g.reference is None for g in groups):
            return cls(conn, **props)
        refs = [g.reference if g.reference is not None else _default_refs_marker(len(g))
                for g in groups]  # fmt: skip
        out = cls(conn, **props)
        object.__setattr__(out, "reference", readonly(np.concatenate(refs), None))
        return out


def _default_refs_marker(n: int) -> np.ndarray:
    return np.full((n, 3), np.nan)


def default_references(axes_x: np.ndarray) -> np.ndarray:
    """Default reference vectors: global z, or global y where the element is nearly along z.

    Parameters
    ----------
    axes_x : (n, 3) array
        Unit element axes [-].

    Returns
    -------
    (n, 3) array
        Reference vectors [-].
    """
    ref = np.zeros_like(axes_x)
    vertical = np.abs(axes_x[:, 2]) > 0.999
    ref[~vertical, 2] = 1.0
    ref[vertical, 1] = 1.0
    return ref
