r"""Rao (2014): a two-link revolute arm bending under its own weight — exact beam theory.

Model (Rao's Fig. 1–3): a vertical pylon of height ``h`` (link 1, clamped to the ground), the
shoulder joint J12 on top, link 2 horizontal of length ``a``, the elbow J23, link 3 horizontal of
length ``a``. Both joints turn about vertical axes, so gravity bends the links and tilts the
shoulder bearings but loads no joint spring. Loads (all downward): link 2's weight ``p`` [N/m],
link 3's ``q`` [N/m], the elbow actuator ``P`` [N] at the elbow, the hand and payload ``Q`` [N]
at the end. The shoulder shaft runs in two radial bearings ``k1``, ``k2`` [N/m] a distance
``d`` [m] apart.

Exact small-deflection theory (Euler–Bernoulli; ``EI_p``, ``EI_2``, ``EI_3`` the bending
stiffnesses of pylon and links, ``EA_p`` the pylon's axial stiffness):

.. math::

    M_{12} &= \tfrac{1}{2} p a^2 + P a + \tfrac{3}{2} q a^2 + 2 Q a
      \quad\text{(moment at the shoulder)}\\
    \phi_{12} &= \frac{M_{12} h}{EI_p} + \frac{M_{12}}{d^2}\Big(\frac{1}{k_1}+\frac{1}{k_2}\Big)
      \quad\text{(pylon tip rotation + bearing tilt)}\\
    F_3 &= q a + Q,\quad M_3 = \tfrac{1}{2} q a^2 + Q a
      \quad\text{(what link 3 hands to link 2 at the elbow)}\\
    \delta_2 &= \frac{p a^4}{8EI_2} + \frac{(P+F_3) a^3}{3EI_2} + \frac{M_3 a^2}{2EI_2},\qquad
    \theta_2 = \frac{p a^3}{6EI_2} + \frac{(P+F_3) a^2}{2EI_2} + \frac{M_3 a}{EI_2}\\
    \delta_3 &= \frac{q a^4}{8EI_3} + \frac{Q a^3}{3EI_3}\\
    Y &= 2a\,\phi_{12} + \delta_2 + a\,\theta_2 + \delta_3 + \delta_{axial},\qquad
    \delta_{axial} = \frac{W h}{EA_p} + \frac{w_p h^2}{2 EA_p}

with ``W`` the weight carried by the pylon top and ``w_p`` the pylon's own weight per length.
``θ2`` is the elbow's rotation relative to the shoulder; the elbow's absolute rotation is
``φ12 + θ2``.

What Rao printed, and how it differs (see :func:`printed`):

- ``M12`` and the pylon rotation ``M12 h / EI_p``: exact.
- bearing tilt ``16 M12/d² (1/k1 + 1/k2)``: the factor 16 is not produced by the couple
  argument (:mod:`stiffkit.core.bearings`); exact is 1.
- ``δ12 = a³/24EI (8P + 24Q + 3ap + 12aq)``: the P and p terms are exact; Q's end moment is
  counted as ``Q a³/EI`` instead of ``Q a³/3 + Q a·a²/2 = 5/6 Q a³/EI`` (20 % high) and link 3's
  weight as ``q a⁴/2EI`` instead of ``(1/3 + 1/4) q a⁴/EI = 7/12 q a⁴/EI`` (14 % low).
- ``φ23 = M23 a/EI`` with ``M23 = aQ + a²q/2``: the rotation link 2's end moment alone causes;
  it omits the end forces ``(P + F3) a²/2EI`` and link 2's weight ``p a³/6EI``.
- ``δ23 = a³/24EI (8Q + 3aq)``: exact (link 3 as a cantilever).
- the printed "total angular deflection at the shoulder" ``a²/2EI (2P + 6Q + ap + 4aq)`` is
  ``(M12 + M23) a/EI``, a bending estimate of the links, not the shoulder's rotation (which is
  the pylon's and the bearings'); ``Y = δ12 + δ23 + 2aφ12 + aφ23`` then applies it with lever
  ``2a``. :func:`printed` evaluates ``Y`` both with that expression and with the pylon and
  bearing rotations the text derives, so the notebook can show each.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._checks import positive_number
from ..core.sections import Section

__all__ = ["RaoArm", "exact", "printed", "urdf", "spec_toml", "stiffkit_values"]

_G = 9.81  # m/s², Pinocchio's default


@dataclass(frozen=True)
class RaoArm:
    """Parameters of Rao's arm (SI). Defaults: a steel arm of realistic size.

    a : link length [m]; h : pylon height [m];
    P : elbow actuator weight [N]; Q : hand + payload weight [N];
    link2, link3, pylon : tube (outer diameter, wall) [m];
    E [Pa], G [Pa], density [kg/m³]: the material (steel);
    k1, k2 : radial bearing stiffness [N/m]; d : bearing spacing [m].
    """

    a: float = 0.5
    h: float = 0.6
    P: float = 4.0 * _G
    Q: float = 5.0 * _G
    link2: tuple[float, float] = (0.08, 0.005)
    link3: tuple[float, float] = (0.06, 0.004)
    pylon: tuple[float, float] = (0.12, 0.008)
    E: float = 2.0e11
    G: float = 7.7e10
    density: float = 7850.0
    k1: float = 2.0e8
    k2: float = 3.0e8
    d: float = 0.1

    def __post_init__(self) -> None:
        units = dict(a="m", h="m", E="Pa", G="Pa", density="kg/m³", k1="N/m", k2="N/m", d="m")
        for k, unit in units.items():
            positive_number(f"RaoArm.{k}", getattr(self, k), unit)
        for k in ("P", "Q"):  # weights
            positive_number(f"RaoArm.{k}", getattr(self, k), "N", allow_zero=True)

    def section(self, which: str) -> Section:
        od, wall = getattr(self, which)
        return Section("tube", {"outer_diameter": od, "wall": wall})

    @property
    def p(self) -> float:
        """Link 2 weight per length [N/m]."""
        return self.density * self.section("link2").area * _G

    @property
    def q(self) -> float:
        """Link 3 weight per length [N/m]."""
        return self.density * self.section("link3").area * _G


def exact(arm: RaoArm) -> dict[str, float]:
    """The exact small-deflection values (module docstring) [rad, m]."""
    a, h, P, Q, p, q = arm.a, arm.h, arm.P, arm.Q, arm.p, arm.q
    EIp, EAp = arm.E * arm.section("pylon").Iy, arm.E * arm.section("pylon").area
    EI2, EI3 = arm.E * arm.section("link2").Iy, arm.E * arm.section("link3").Iy
    M12 = 0.5 * p * a**2 + P * a + 1.5 * q * a**2 + 2 * Q * a
    phi_pylon = M12 * h / EIp
    phi_bearing = M12 / arm.d**2 * (1 / arm.k1 + 1 / arm.k2)
    F3, M3 = q * a + Q, 0.5 * q * a**2 + Q * a
    delta2 = p * a**4 / (8 * EI2) + (P + F3) * a**3 / (3 * EI2) + M3 * a**2 / (2 * EI2)
    theta2 = p * a**3 / (6 * EI2) + (P + F3) * a**2 / (2 * EI2) + M3 * a / EI2
    delta3 = q * a**4 / (8 * EI3) + Q * a**3 / (3 * EI3)
    W = p * a + q * a + P + Q
    wp = arm.density * arm.section("pylon").area * _G
    axial = W * h / EAp + wp * h**2 / (2 * EAp)
    phi12 = phi_pylon + phi_bearing
    Y = 2 * a * phi12 + delta2 + a * theta2 + delta3 + axial
    return {"M12": M12, "phi12_pylon": phi_pylon, "phi12_bearing": phi_bearing, "phi12": phi12,
            "delta2": delta2, "theta2": theta2, "delta3": delta3, "axial": axial, "Y": Y}


def printed(arm: RaoArm) -> dict[str, float]:
    """Rao's printed formulas, read as written (``EI`` = link 2's for δ12/φ12, link 3's for
    δ23; φ23 uses link 2's, the link whose end it describes)."""
    a, h, P, Q, p, q = arm.a, arm.h, arm.P, arm.Q, arm.p, arm.q
    EIp = arm.E * arm.section("pylon").Iy
    EI2, EI3 = arm.E * arm.section("link2").Iy, arm.E * arm.section("link3").Iy
    M12 = 2 * a * Q + a * P + 1.5 * a**2 * q + 0.5 * a**2 * p
    M23 = a * Q + 0.5 * a**2 * q
    phi_pylon = M12 * h / EIp
    phi_bearing = 16 * M12 / arm.d**2 * (1 / arm.k1 + 1 / arm.k2)
    phi12_total = a**2 / (2 * EI2) * (2 * P + 6 * Q + a * p + 4 * a * q)
    delta12 = a**3 / (24 * EI2) * (8 * P + 24 * Q + 3 * a * p + 12 * a * q)
    phi23 = M23 * a / EI2
    delta23 = a**3 / (24 * EI3) * (8 * Q + 3 * a * q)
    Y_as_printed = delta12 + delta23 + 2 * a * phi12_total + a * phi23
    Y_with_shoulder = delta12 + delta23 + 2 * a * (phi_pylon + phi_bearing) + a * phi23
    return {"M12": M12, "phi12_pylon": phi_pylon, "phi12_bearing": phi_bearing,
            "phi12_total": phi12_total, "delta12": delta12, "phi23": phi23,
            "delta23": delta23, "Y_as_printed": Y_as_printed, "Y_with_shoulder": Y_with_shoulder}


def urdf(arm: RaoArm = RaoArm()) -> str:
    """URDF of the arm stretched along +x (z up); lumped URDF masses match the beams."""
    a, h = arm.a, arm.h
    m2, m3 = arm.p * a / _G, arm.q * a / _G

    def inertial(mass, x):
        return (f'<inertial><origin xyz="{x} 0 0"/><mass value="{mass:.12g}"/>'
                '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>')

    return f"""<?xml version="1.0"?>
<!-- Rao (2014) two-link arm: pylon h = {h} m, links a = {a} m, written by
     stiffkit.examples.rao_arm.urdf(). Joint axes vertical: gravity loads links and bearings,
     not the joint springs. -->
<robot name="rao_arm">
  <link name="ground"/>
  <joint name="J12" type="revolute"><parent link="ground"/><child link="link2"/>
    <origin xyz="0 0 {h}"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1"/></joint>
  <link name="link2">{inertial(m2, a / 2)}</link>
  <joint name="elbow_actuator_mount" type="fixed"><parent link="link2"/>
    <child link="elbow_actuator"/><origin xyz="{a} 0 0"/></joint>
  <link name="elbow_actuator">{inertial(arm.P / _G, 0)}</link>
  <joint name="J23" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="{a} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1"/></joint>
  <link name="link3">{inertial(m3, a / 2)}</link>
  <joint name="hand_mount" type="fixed"><parent link="link3"/><child link="hand"/>
    <origin xyz="{a} 0 0"/></joint>
  <link name="hand">{inertial(arm.Q / _G, 0)}</link>
</robot>
"""


def spec_toml(arm: RaoArm = RaoArm()) -> str:
    """Stiffness spec: joint springs (unloaded here), the shoulder bearings' tilt stiffness
    d² k1 k2 / (k1 + k2), steel tubes for the pylon (on the ground link) and both links."""
    from ..core.bearings import two_bearing_tilt_stiffness

    tilt = two_bearing_tilt_stiffness(arm.k1, arm.k2, arm.d)

    def tube(which):
        od, wall = getattr(arm, which)
        return f'{{ shape = "tube", outer_diameter = {od}, wall = {wall} }}'

    return f"""# Rao (2014) arm, written by stiffkit.examples.rao_arm.spec_toml()
[materials.arm_steel]
E = {arm.E}
G = {arm.G}
density = {arm.density}

[joints.J12]
stiffness = 1.0e5            # N·m/rad (vertical axis: gravity does not load it)
# tilt = d² k1 k2/(k1+k2) [N·m/rad], k1 = {arm.k1:g} N/m, k2 = {arm.k2:g} N/m, d = {arm.d} m
tilt = {tilt:.10g}

[joints.J23]
stiffness = 1.0e5            # N·m/rad

[links.ground]               # the pylon, clamped at the floor
material = "arm_steel"
section = {tube("pylon")}
points = [[0, 0, 0], [0, 0, {arm.h}]]

[links.link2]
material = "arm_steel"
section = {tube("link2")}

[links.link3]
material = "arm_steel"
section = {tube("link3")}

[tip]
frame = "hand"
"""


def stiffkit_values(robot=None) -> dict[str, float]:
    """φ12, the elbow's absolute rotation and Y from stiffkit's general machinery (``vjm``,
    distributed self-weight) on the bundled ``rao_arm`` (or ``robot``) stretched along x."""
    import numpy as np

    from ..robot import load_robot
    from ..stiffness import deflection

    robot = load_robot("rao_arm") if robot is None else robot
    q = np.zeros(2)
    shoulder = deflection(robot, q, gravity="distributed", method="vjm", frame="link2")
    elbow = deflection(robot, q, gravity="distributed", method="vjm", frame="link3")
    hand = deflection(robot, q, gravity="distributed", method="vjm", frame="hand")
    return {"phi12": float(shoulder.rotation[1]), "phi_elbow": float(elbow.rotation[1]),
            "theta2": float(elbow.rotation[1] - shoulder.rotation[1]),
            "Y": float(-hand.translation[2])}
