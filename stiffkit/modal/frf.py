r"""The tool-point frequency response (receptance) from the modes.

.. math:: H(\omega) = \sum_r \frac{t_r t_r^T}{\omega_r^2 - \omega^2 + 2 i \zeta_r \omega_r
          \omega} + R, \qquad t_r = (J\varphi)_r,

with unit-modal-mass modes, their tool twists ``t_r`` and ``R`` the residual (static)
compliance of the massless directions (:mod:`.eigen`). ``H`` is 6x6 complex, [m/N, m/(N·m);
rad/N, rad/(N·m)], ``δx̂ = H(ω) ŵ`` for a harmonic wrench ``w = Re(ŵ e^{iωt})`` at the tool
frame (its frame and reference frame are the modal result's). At ``ω = 0`` it is the static
compliance of the same method, exactly. The *dynamic stiffness* machining engineers read is
``1/|H_jj(ω)|`` [N/m]; its minimum over ω is the weakest direction's resonance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._arrays import readonly
from .._optional import pyplot
from ..errors import InputError

__all__ = ["FrequencyResponse", "receptance", "frequency_grid", "COMPONENTS"]

COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")
_UNITS = {("t", "t"): "m/N", ("t", "r"): "m/(N·m)", ("r", "t"): "rad/N",
          ("r", "r"): "rad/(N·m)"}


def _index(c) -> int:
    if isinstance(c, str) and c in COMPONENTS:
        return COMPONENTS.index(c)
    if isinstance(c, (int, np.integer)) and not isinstance(c, bool) and 0 <= c < 6:
        return int(c)
    raise InputError(f"component {c!r} is not one of {', '.join(COMPONENTS)} (or 0..5)")


def entry_unit(i: int, j: int) -> str:
    """Unit of ``H[i, j]``."""
    return _UNITS[("t" if i < 3 else "r", "t" if j < 3 else "r")]


def frequency_grid(fmin: float, fmax: float, n: int = 400, *, log: bool = True) -> np.ndarray:
    """``n`` frequencies [Hz] from ``fmin`` to ``fmax`` (logarithmic, or linear with
    ``log=False``). Raises :class:`InputError` for an empty or negative range."""
    try:
        lo, hi = float(fmin), float(fmax)
    except (TypeError, ValueError):
        raise InputError(f"a frequency range needs two numbers in Hz, got {fmin!r}, {fmax!r}") \
            from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi <= lo:
        raise InputError(f"frequency range {fmin!r} to {fmax!r} Hz is empty or negative; give "
                         "0 <= fmin < fmax (fmin > 0 on a log scale)")
    if log and lo <= 0:
        raise InputError(f"a logarithmic frequency range needs fmin > 0 Hz, got {fmin!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise InputError(f"a frequency range needs n >= 2 points, got {n!r}")
    return np.geomspace(lo, hi, int(n)) if log else np.linspace(lo, hi, int(n))


def receptance(tool_shapes: np.ndarray, omega: np.ndarray, zeta: np.ndarray,
               residual: np.ndarray, frequencies: np.ndarray) -> np.ndarray:
    """``H`` (k, 6, 6) complex at ``frequencies`` [Hz] (module docstring)."""
    w = 2.0 * np.pi * np.asarray(frequencies, dtype=float)
    den = omega[None, :] ** 2 - w[:, None] ** 2 + 2j * zeta[None, :] * omega[None, :] * w[:, None]
    outer = np.einsum("ir,jr->rij", tool_shapes, tool_shapes)
    return np.einsum("kr,rij->kij", 1.0 / den, outer) + residual[None, :, :]


@dataclass(frozen=True)
class FrequencyResponse:
    """Receptance ``H(ω)`` of the tool frame (module docstring).

    Attributes
    ----------
    frequencies : ndarray (k,)
        [Hz].
    receptance : ndarray (k, 6, 6) complex
        [m/N, m/(N·m); rad/N, rad/(N·m)], rows: displacement, columns: wrench components.
    static_compliance : ndarray (6, 6)
        ``H(0)``: the method's static compliance.
    frame, reference_frame, method, robot : str
    """

    frequencies: np.ndarray
    receptance: np.ndarray
    static_compliance: np.ndarray
    frame: str
    reference_frame: str
    method: str
    robot: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequencies", readonly(self.frequencies))
        object.__setattr__(self, "receptance", readonly(self.receptance, complex))
        object.__setattr__(self, "static_compliance", readonly(self.static_compliance))

    def entry(self, row="x", col=None) -> np.ndarray:
        """``H[:, row, col]`` (complex, k); ``col`` defaults to ``row`` (a driving point)."""
        i = _index(row)
        j = i if col is None else _index(col)
        return self.receptance[:, i, j]

    def magnitude(self, row="x", col=None) -> np.ndarray:
        """``|H_ij(ω)|`` [m/N, ...]."""
        return np.abs(self.entry(row, col))

    def phase(self, row="x", col=None, *, degrees: bool = True) -> np.ndarray:
        """Phase of ``H_ij`` (unwrapped), in degrees (or rad)."""
        p = np.unwrap(np.angle(self.entry(row, col)))
        return np.degrees(p) if degrees else p

    def dynamic_stiffness(self, row="x", col=None) -> np.ndarray:
        """``1/|H_ij(ω)|`` [N/m, N·m/rad, ...]."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.magnitude(row, col)

    def min_dynamic_stiffness(self, row="x") -> tuple[float, float]:
        """Smallest ``1/|H_jj|`` on the grid and the frequency [Hz] where it occurs."""
        k = self.dynamic_stiffness(row)
        i = int(np.argmin(k))
        return float(k[i]), float(self.frequencies[i])

    def plot(self, entries=("x", "y", "z"), *, stiffness: bool = False, fig=None):
        """Bode plot (magnitude, log-log, and phase) of driving-point entries ``H_jj``, or of
        pairs ``(row, col)``; ``stiffness=True`` draws the dynamic stiffness ``1/|H|`` instead
        of the magnitude. Returns the matplotlib figure."""
        plt = pyplot(needed_for="Bode plots")
        if fig is None:
            fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.0))
        else:
            ax_m, ax_p = fig.subplots(2, 1, sharex=True)
        units = set()
        for e in entries:
            row, col = (e, e) if not isinstance(e, tuple) else e
            i, j = _index(row), _index(col)
            label = f"H_{COMPONENTS[i]}{COMPONENTS[j]}"
            if stiffness:
                ax_m.loglog(self.frequencies, self.dynamic_stiffness(i, j), label=f"1/|{label}|")
                units.add(entry_unit(i, j).replace("m/N", "N/m").replace(
                    "rad/(N·m)", "N·m/rad"))
            else:
                ax_m.loglog(self.frequencies, self.magnitude(i, j), label=f"|{label}|")
                units.add(entry_unit(i, j))
            ax_p.semilogx(self.frequencies, self.phase(i, j), label=label)
        what = "dynamic stiffness 1/|H|" if stiffness else "receptance |H|"
        ax_m.set_ylabel(f"{what} [{', '.join(sorted(units))}]")
        ax_m.grid(True, which="both", alpha=0.3)
        ax_m.legend(loc="best", fontsize=8)
        ax_m.set_title(f"{self.robot}: tool-point FRF at {self.frame!r} ({self.method}, "
                       f"{self.reference_frame})", fontsize=10)
        ax_p.set_ylabel("phase [deg]")
        ax_p.set_xlabel("frequency [Hz]")
        ax_p.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        return fig

    def to_dict(self) -> dict:
        """JSON-ready: frequencies and the real and imaginary parts of ``H``."""
        return {"robot": self.robot, "frame": self.frame,
                "reference_frame": self.reference_frame, "method": self.method,
                "frequencies_hz": self.frequencies.tolist(),
                "receptance_real": self.receptance.real.tolist(),
                "receptance_imag": self.receptance.imag.tolist(),
                "units": "m/N, m/(N·m); rad/N, rad/(N·m) (rows displacement, columns wrench)"}
