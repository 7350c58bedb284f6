"""The result of a modal analysis: natural frequencies, mode shapes, effective masses."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._arrays import readonly
from ..errors import InputError
from .damping import damping_ratios
from .frf import COMPONENTS, FrequencyResponse, frequency_grid, receptance

__all__ = ["ModalResult"]

_MASS_UNITS = ("kg", "kg", "kg", "kg·m²", "kg·m²", "kg·m²")


@dataclass(frozen=True)
class ModalResult:
    r"""Natural frequencies and modes of a robot at one configuration.

    Mode shapes are normalised to **unit modal mass**: :math:`\varphi_r^T M \varphi_r = 1` and
    :math:`\varphi_r^T K \varphi_r = \omega_r^2` (``M``, ``K`` over :attr:`coordinates`), so a
    shape has the units of its coordinate per :math:`\sqrt{\text{kg·m²}}`-like modal unit; only
    ratios within a shape (and the quantities below) are physical.

    Attributes
    ----------
    frequencies : ndarray (m,)
        Natural frequencies ``f_r = ω_r / 2π`` [Hz], ascending.
    angular_frequencies : ndarray (m,)
        ``ω_r`` [rad/s].
    shapes : ndarray (n, m)
        Mode shapes over the method's modal coordinates (columns).
    coordinates, coordinate_units : tuple of str
        Name and unit of each modal coordinate: the joints with a finite spring (``joints``),
        plus the virtual joints of beams and bearings (``vjm``), or the structure's mass DOFs
        (``msa``: ``"node 12 uy"``, global axes).
    joint_shapes : ndarray (nv, m)
        Each mode's robot joint deflections [rad or m] (0 for rigid joints).
    tool_shapes : ndarray (6, m)
        Each mode's twist of the tool frame ``[δp; δφ]`` [m, rad] in ``reference_frame``.
    effective_masses : ndarray (m, 6)
        Modal effective mass at the tool frame per direction of ``reference_frame``,
        ``1 / (t_r)_d²`` [kg for x, y, z; kg·m² for rx, ry, rz]: the mass of the one-DoF
        oscillator that mode ``r`` is at the tool in direction ``d`` (its stiffness is
        ``ω_r²`` times it); ``inf`` where the mode does not move the tool that way.
    damping_ratios : ndarray (m,) or None
        ``ζ_r`` [-] from ``damping=`` or the spec's ``[damping]``; None without damping.
    static_compliance : ndarray (6, 6)
        The method's static compliance at the tool [m/N, m/(N·m); rad/N, rad/(N·m)] (the
        tangent compliance with ``gravity=True``): ``Σ_r t_r t_rᵀ / ω_r² + residual``.
    residual_compliance : ndarray (6, 6)
        Static compliance of the massless directions (condensed, not modes; 0 for ``joints``).
    n_massless : int
        Number of massless directions condensed.
    q : ndarray (nq,)
    frame, reference_frame, method, robot : str
    mass : str
        ``"urdf"`` or ``"beams"``.
    beam_mass : str or None
        ``"consistent"`` or ``"lumped"`` (with ``mass="beams"``).
    beam_elements : int
        Elements per straight beam piece.
    gravity : bool
        Whether the geometric stiffness of self-weight (and payload) is in.
    payload : float
        Point mass at the tool frame's origin [kg].
    length_scale : float
        The robot's characteristic length [m], to compare a mode's tool rotation with its
        translation (:meth:`dominant_directions`).
    """

    frequencies: np.ndarray
    angular_frequencies: np.ndarray
    shapes: np.ndarray
    coordinates: tuple[str, ...]
    coordinate_units: tuple[str, ...]
    joint_shapes: np.ndarray
    tool_shapes: np.ndarray
    effective_masses: np.ndarray
    damping_ratios: np.ndarray | None
    static_compliance: np.ndarray
    residual_compliance: np.ndarray
    n_massless: int
    q: np.ndarray
    frame: str
    reference_frame: str
    method: str
    robot: str
    mass: str
    beam_mass: str | None
    beam_elements: int
    gravity: bool
    payload: float
    length_scale: float = 1.0
    damping: Any = field(default=None, repr=False, compare=False)
    details: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        for k in ("frequencies", "angular_frequencies", "shapes", "joint_shapes", "tool_shapes",
                  "effective_masses", "static_compliance", "residual_compliance", "q"):
            object.__setattr__(self, k, readonly(getattr(self, k)))
        if self.damping_ratios is not None:
            object.__setattr__(self, "damping_ratios", readonly(self.damping_ratios))

    def __repr__(self) -> str:
        f = ", ".join(f"{v:.4g}" for v in self.frequencies[:6])
        more = ", ..." if self.frequencies.size > 6 else ""
        return (f"ModalResult({self.robot!r}, method={self.method!r}, mass={self.mass!r}, "
                f"frame={self.frame!r}, {self.n_modes} modes: [{f}{more}] Hz)")

    @property
    def n_modes(self) -> int:
        return int(self.frequencies.size)

    @property
    def first_frequency(self) -> float:
        """The lowest natural frequency [Hz] (``inf`` without modes)."""
        return float(self.frequencies[0]) if self.n_modes else float("inf")

    def dominant_directions(self) -> tuple[str, ...]:
        """Per mode, the axis along which the tool point moves most (``"x"``, ``"y"``,
        ``"z"``), or about which it turns most (``"rx"`` ...) when its rotation, counted at
        :attr:`length_scale` [m], is over ten times its translation; ``"-"`` when the tool does
        not move."""
        out = []
        for t in np.abs(self.tool_shapes).T:
            lin, ang = float(t[:3].max()), float(t[3:].max()) * self.length_scale
            if lin == 0.0 and ang == 0.0:
                out.append("-")
            elif ang > 10.0 * lin:
                out.append(COMPONENTS[3 + int(np.argmax(t[3:]))])
            else:
                out.append(COMPONENTS[int(np.argmax(t[:3]))])
        return tuple(out)

    def compliance_shares(self) -> np.ndarray:
        """(m, 6): each mode's share ``(t_r)_d² / ω_r²`` of the tool's static compliance
        ``C_dd`` per direction [m/N or rad/(N·m)]."""
        return (self.tool_shapes.T ** 2) / self.angular_frequencies[:, None] ** 2

    def lowest_along(self, direction, *, share: float = 0.05) -> float:
        """The lowest natural frequency [Hz] whose mode moves the tool along ``direction``.

        ``direction`` is a 3-vector (a translation, reference-frame axes), a 6-vector
        (a twist direction) or a component name (``"x"`` ... ``"rz"``). A mode counts when it
        carries at least ``share`` of the modal part of the tool's static compliance along that
        direction, ``(dᵀ t_r)² / ω_r² ≥ share · Σ_s (dᵀ t_s)² / ω_s²``. ``inf`` when no mode
        moves the tool that way.
        """
        d = _direction(direction)
        if not (isinstance(share, (int, float)) and 0.0 < share <= 1.0):
            raise InputError(f"share must be a fraction in (0, 1], got {share!r}")
        c = (d @ self.tool_shapes) ** 2 / self.angular_frequencies ** 2
        total = float(c.sum())
        if total <= 0.0:
            return float("inf")
        hit = np.flatnonzero(c >= share * total)
        return float(self.frequencies[hit[0]]) if hit.size else float("inf")

    # ------------------------------------------------------------------ response
    def frequency_response(self, frequencies=None, *, fmin: float | None = None,
                           fmax: float | None = None, n: int = 400,
                           damping=None) -> FrequencyResponse:
        """The tool-point receptance ``H(ω)`` (:mod:`stiffkit.modal.frf`).

        Parameters
        ----------
        frequencies : array-like, optional
            Frequencies [Hz] (≥ 0, finite); or give ``fmin``, ``fmax`` [Hz] (and ``n``) for a
            logarithmic grid.
        damping : optional
            Overrides this result's damping (same forms as :func:`stiffkit.modal.modal`).
        """
        from .damping import as_damping

        zeta = self.damping_ratios
        if damping is not None:
            zeta = damping_ratios(as_damping(damping, None), self.angular_frequencies)
        if zeta is None:
            raise InputError(
                "the frequency response needs damping: give damping=0.02 (a modal ratio), a "
                "list of ratios or {'alpha': α, 'beta': β} (Rayleigh), here or to modal() "
                "(--damping on the command line), or a [damping] table in the spec")
        if frequencies is None:
            if fmin is None or fmax is None:
                raise InputError("give frequencies=[...] in Hz, or fmin= and fmax= [Hz]")
            f = frequency_grid(fmin, fmax, n)
        else:
            try:
                f = np.asarray(frequencies, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise InputError(f"frequencies must be numbers in Hz, got {frequencies!r}") \
                    from None
            if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
                raise InputError("frequencies must be a non-empty list of finite numbers "
                                 f">= 0 Hz, got {frequencies!r}")
        H = receptance(self.tool_shapes, self.angular_frequencies, zeta,
                       self.residual_compliance, f)
        return FrequencyResponse(f, H, self.static_compliance, self.frame, self.reference_frame,
                                 self.method, self.robot)

    # ------------------------------------------------------------------ output
    def table(self, modes: int | None = None) -> str:
        """Plain-text table: frequency, damping, dominant tool motion and effective masses."""
        m = self.n_modes if modes is None else min(int(modes), self.n_modes)
        head = (f"{'mode':>4}  {'f [Hz]':>10}  {'zeta':>6}  {'tool moves mostly':>17}  "
                + "  ".join(f"{'m_' + c:>10}" for c in COMPONENTS))
        units = (" " * 47 + "  ".join(f"{'[' + u + ']':>10}" for u in _MASS_UNITS))
        lines = [head, units]
        dominant = self.dominant_directions()
        for r in range(m):
            dom = dominant[r]
            z = "-" if self.damping_ratios is None else f"{self.damping_ratios[r]:.3g}"
            masses = "  ".join(f"{v:>10.4g}" if np.isfinite(v) else f"{'inf':>10}"
                               for v in self.effective_masses[r])
            lines.append(f"{r + 1:>4}  {self.frequencies[r]:>10.5g}  {z:>6}  "
                         f"{dom:>17}  {masses}")
        return "\n".join(lines)

    def to_dict(self, modes: int | None = None) -> dict[str, Any]:
        """JSON-ready summary (infinite effective masses as None)."""
        m = self.n_modes if modes is None else min(int(modes), self.n_modes)
        eff = [[None if not np.isfinite(v) else float(v) for v in row]
               for row in self.effective_masses[:m]]
        return {
            "robot": self.robot, "method": self.method, "mass": self.mass,
            "beam_mass": self.beam_mass, "beam_elements": self.beam_elements,
            "gravity": self.gravity, "payload_kg": self.payload, "frame": self.frame,
            "reference_frame": self.reference_frame, "q": self.q.tolist(),
            "normalisation": "unit modal mass (phi^T M phi = 1)",
            "frequencies_hz": self.frequencies[:m].tolist(),
            "damping_ratios": None if self.damping_ratios is None
            else self.damping_ratios[:m].tolist(),
            "tool_shapes": self.tool_shapes[:, :m].T.tolist(),
            "tool_shape_units": "m, m, m, rad, rad, rad per unit modal coordinate",
            "joint_shapes": self.joint_shapes[:, :m].T.tolist(),
            "effective_masses": eff,
            "effective_mass_units": ", ".join(_MASS_UNITS),
            "n_modes": self.n_modes, "n_massless": self.n_massless,
            "static_compliance": self.static_compliance.tolist(),
        }


def _direction(direction) -> np.ndarray:
    if isinstance(direction, str):
        if direction not in COMPONENTS:
            raise InputError(f"direction {direction!r} is not one of {', '.join(COMPONENTS)}")
        return np.eye(6)[COMPONENTS.index(direction)]
    try:
        d = np.asarray(direction, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"direction must be 3 or 6 numbers or a component name, got "
                         f"{direction!r}") from None
    if d.size == 3:
        d = np.concatenate([d, np.zeros(3)])
    n = float(np.linalg.norm(d)) if d.size == 6 else 0.0
    if d.size != 6 or not np.isfinite(n) or n == 0.0:
        raise InputError(f"direction must be a non-zero 3-vector (translation) or 6-vector, "
                         f"got {direction!r}")
    return d / n
