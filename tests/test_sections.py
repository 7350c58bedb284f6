"""Cross-section properties and beam compliance against independent sources."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stiffkit.core.beams import cantilever_compliance
from stiffkit.core.bearings import rao_printed_tilt_compliance, two_bearing_tilt_stiffness
from stiffkit.core.materials import BUILTIN_MATERIALS
from stiffkit.core.sections import Section
from stiffkit.errors import InputError, SpecError


def _grid_properties(inside, half_w, half_h, n=2001):
    """A, Iy = ∫z² dA, Iz = ∫y² dA by midpoint quadrature on an n x n grid (second method)."""
    y = (np.arange(n) + 0.5) / n * 2 * half_w - half_w
    z = (np.arange(n) + 0.5) / n * 2 * half_h - half_h
    Y, Z = np.meshgrid(y, z, indexing="ij")
    m = inside(Y, Z)
    dA = (2 * half_w / n) * (2 * half_h / n)
    return m.sum() * dA, (Z**2 * m).sum() * dA, (Y**2 * m).sum() * dA


@pytest.mark.parametrize(
    "shape, dims, inside, hw, hh",
    [
        ("circle", {"diameter": 0.05}, lambda y, z: y**2 + z**2 <= 0.025**2, 0.025, 0.025),
        ("tube", {"outer_diameter": 0.09, "wall": 0.004},
         lambda y, z: (y**2 + z**2 <= 0.045**2) & (y**2 + z**2 >= 0.041**2), 0.045, 0.045),
        ("rectangle", {"width": 0.03, "height": 0.08},
         lambda y, z: np.ones_like(y, bool), 0.015, 0.04),
        ("box", {"width": 0.06, "height": 0.1, "wall": 0.005},
         lambda y, z: (np.abs(y) >= 0.025) | (np.abs(z) >= 0.045), 0.03, 0.05),
    ],
)
def test_area_and_second_moments_by_quadrature(shape, dims, inside, hw, hh):
    s = Section(shape, dims)
    A, Iy, Iz = _grid_properties(inside, hw, hh)
    np.testing.assert_allclose([s.area, s.Iy, s.Iz], [A, Iy, Iz], rtol=3e-3)


@pytest.mark.parametrize("ratio, k1", [(1.0, 0.1406), (1.5, 0.196), (2.0, 0.229), (3.0, 0.263),
                                       (5.0, 0.291), (10.0, 0.312)])
def test_rectangle_torsion_constant_table(ratio, k1):
    """Timoshenko & Goodier, Theory of Elasticity, §109 table: J = k1 a b³ (a/b = ratio)."""
    b = 0.01
    s = Section("rectangle", {"width": ratio * b, "height": b})
    np.testing.assert_allclose(s.J / (ratio * b * b**3), k1, atol=6e-4)
    assert s.J < s.Iy + s.Iz  # not the polar moment


def test_box_torsion_roark():
    """Roark's Formulas (7th ed., Table 10.7 case 16), hollow rectangle of uniform wall t:
    J = 2 t² (a−t)² (b−t)² / (a t + b t − 2 t²)."""
    a, b, t = 0.06, 0.1, 0.005
    s = Section("box", {"width": a, "height": b, "wall": t})
    roark = 2 * t * t * (a - t) ** 2 * (b - t) ** 2 / (a * t + b * t - 2 * t * t)
    np.testing.assert_allclose(s.J, roark, rtol=1e-12)


def test_tube_forms_and_shear_coefficient():
    a = Section("tube", {"outer_diameter": 0.09, "wall": 0.004})
    b = Section("tube", {"outer_diameter": 0.09, "inner_diameter": 0.082})
    np.testing.assert_allclose([a.area, a.J], [b.area, b.J], rtol=1e-14)
    np.testing.assert_allclose(a.J, math.pi * (0.09**4 - 0.082**4) / 32, rtol=1e-14)
    # Cowper (1966) solid circle, ν = 0.3: 6(1+ν)/(7+6ν) = 0.8864
    c = Section("circle", {"diameter": 0.01})
    np.testing.assert_allclose(c.shear_coefficients(0.3), (7.8 / 8.8,) * 2, rtol=1e-14)
    with pytest.raises(SpecError, match="exactly one of 'wall' or 'inner_diameter'"):
        Section("tube", {"outer_diameter": 0.09})


def test_builtin_materials():
    steel, alu = BUILTIN_MATERIALS["steel"], BUILTIN_MATERIALS["aluminium"]
    assert (steel.E, steel.G, steel.density) == (2.0e11, 7.7e10, 7850.0)
    assert (alu.E, alu.G, alu.density) == (6.9e10, 2.6e10, 2700.0)
    np.testing.assert_allclose(steel.poisson_ratio, 2.0e11 / 1.54e11 - 1, rtol=1e-14)


def test_cantilever_closed_forms():
    """Gere & Timoshenko cantilever tip formulas: PL³/3EI, PL²/2EI, ML/EI, PL/EA, TL/GJ."""
    L, E, G, A, Iy, Iz, J = 0.7, 2e11, 8e10, 3e-4, 2e-8, 5e-8, 4e-8
    C = cantilever_compliance(L, E, G, A, Iy, Iz, J)
    np.testing.assert_allclose(np.diag(C), [L / (E * A), L**3 / (3 * E * Iz), L**3 / (3 * E * Iy),
                                            L / (G * J), L / (E * Iy), L / (E * Iz)], rtol=1e-14)
    np.testing.assert_allclose([C[1, 5], C[2, 4]], [L**2 / (2 * E * Iz), -(L**2) / (2 * E * Iy)],
                               rtol=1e-14)
    np.testing.assert_array_equal(C, C.T)
    assert np.all(np.linalg.eigvalsh(C) > 0)
    with pytest.raises(InputError, match="beam length"):
        cantilever_compliance(0.0, E, G, A, Iy, Iz, J)


def test_two_bearing_tilt():
    """A couple M/d on bearings k1, k2: tilt = (M/d)(1/k1 + 1/k2)/d. Check by superposing the
    two bearing deflections numerically for M = 10 N·m. The printed variant is Rao (2014)
    §II's bearing equation as the seed transcript prints it (line breaks as spaces):
    "ф12 𝐵 = 16𝑀12 𝑑2 ∗ 1 𝑘1 + 1 𝑘2", i.e. 16 M12/d² (1/k1 + 1/k2); its factor is read off
    that text here, not taken from the code."""
    import re

    k1, k2, d, M = 2e8, 5e8, 0.12, 10.0
    F = M / d
    tilt = (F / k1 + F / k2) / d
    np.testing.assert_allclose(M / two_bearing_tilt_stiffness(k1, k2, d), tilt, rtol=1e-14)
    printed = "ф12 𝐵 = 16𝑀12 𝑑2 ∗ 1 𝑘1 + 1 𝑘2"
    factor = int(re.search(r"= (\d+)𝑀12", printed).group(1))
    transcription = factor * M / d**2 * (1 / k1 + 1 / k2)
    np.testing.assert_allclose(rao_printed_tilt_compliance(k1, k2, d) * M, transcription,
                               rtol=1e-14)
    np.testing.assert_allclose(transcription / tilt, 16.0, rtol=1e-14)  # the misprint's size
    with pytest.raises(InputError, match=r"d must be a finite positive number \[m\], got -1"):
        two_bearing_tilt_stiffness(k1, k2, -1.0)


def test_positive_number_checks_share_one_wording():
    """The Python API's scalar checks (beams, bearings, the bundled examples, probe loads) name the
    argument, its unit and the bad value, and refuse bools, NaN and infinities."""
    from stiffkit._checks import positive_number
    from stiffkit.examples.rao_arm import RaoArm
    from stiffkit.examples.rss6 import RSS6

    assert positive_number("x", np.float32(2.5), "m") == 2.5
    assert positive_number("x", 0, allow_zero=True) == 0.0
    for bad in (True, float("nan"), float("inf"), -1.0, 0.0, "1", None):
        with pytest.raises(InputError, match="x must be a finite positive number"):
            positive_number("x", bad)
    with pytest.raises(InputError, match=r"RaoArm.k1 must be a finite positive number \[N/m\]"):
        RaoArm(k1=0.0)
    with pytest.raises(InputError, match=r"RaoArm.P must be a finite non-negative number \[N\]"):
        RaoArm(P=-1.0)
    with pytest.raises(InputError, match=r"RSS6.diameter must be a finite positive number \[m\]"):
        RSS6(diameter=float("nan"))
    with pytest.raises(InputError, match=r"beam Iy must be a finite positive number \[m⁴\]"):
        cantilever_compliance(1.0, 2e11, 8e10, 1e-4, 0.0, 1e-8, 1e-8)
    from stiffkit.identification.design import axis_loads

    with pytest.raises(InputError, match=r"force must be a finite positive number \[N\]"):
        axis_loads(True)
