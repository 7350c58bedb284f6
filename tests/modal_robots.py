"""Small robots with known vibration, for the modal tests (URDF text + spec, all offline)."""

from __future__ import annotations

import numpy as np

import stiffkit

G0 = 9.81  # m/s², Pinocchio's default gravity magnitude (−z)


def _inertial(mass: float, com, inertia) -> str:
    ixx, iyy, izz = inertia
    return (f'<inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>')


def pendulum(k: float, m: float, l: float, Ic: float, *, rotor=None, gear=None,
             mass_at_tip: bool = False) -> stiffkit.Robot:
    """A rigid link on a torsion spring ``k`` [N·m/rad] about y: centre of mass ``l`` [m] out
    along the link's x, mass ``m`` [kg], inertia ``Ic`` [kg·m²] about y at the centre of mass.
    A tool frame at x = 2 l. ``mass_at_tip``: the link is massless and its mass sits on a
    second link welded at the tool (a welded, separate URDF link)."""
    body = "" if mass_at_tip else _inertial(m, (l, 0, 0), (Ic, Ic, Ic))
    tool_body = _inertial(m, (0, 0, 0), (Ic, Ic, Ic)) if mass_at_tip else ""
    text = f"""<robot name="pendulum">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
    <limit lower="-4" upper="4" effort="1" velocity="1"/></joint>
  <link name="arm">{body}</link>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="{2 * l if not mass_at_tip else l} 0 0"/></joint>
  <link name="tool">{tool_body}</link>
</robot>"""
    js = stiffkit.JointSpec("j", k, rotor_inertia=rotor, gear_ratio=gear)
    return stiffkit.load_robot(text, stiffkit.StiffnessSpec(joints={"j": js}, tip="tool"))


def planar_2r(k1, k2, *, L1=0.6, a1=0.25, a2=0.3, m1=8.0, m2=5.0, I1=0.2, I2=0.1,
              L2=0.5) -> stiffkit.Robot:
    """Two links in the xy plane, joints about z: link i of mass ``m_i`` [kg] with its centre of
    mass ``a_i`` [m] along x and inertia ``I_i`` [kg·m²] about z there; joint 2 at x = ``L1``."""
    text = f"""<robot name="two">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-4" upper="4" effort="1" velocity="1"/></joint>
  <link name="l1">{_inertial(m1, (a1, 0, 0), (0.01, 0.01, I1))}</link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4" upper="4" effort="1" velocity="1"/></joint>
  <link name="l2">{_inertial(m2, (a2, 0, 0), (0.01, 0.01, I2))}</link>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="{L2} 0 0"/></joint>
  <link name="tool"/>
</robot>"""
    joints = {"j1": stiffkit.JointSpec("j1", k1), "j2": stiffkit.JointSpec("j2", k2)}
    return stiffkit.load_robot(text, stiffkit.StiffnessSpec(joints=joints, tip="tool"))


def cantilever(length=0.5, *, section="rectangle", shear=False, rpy="0 0 0") -> stiffkit.Robot:
    """A rigid joint (``stiffness = inf``) holding a straight steel beam of ``length`` [m]
    along its x to a tool frame: a clamped-free cantilever (tests/test_vjm.py's arm)."""
    from test_vjm import one_link_arm

    return one_link_arm(length=length, rpy=rpy, shear=shear, section=section)


def bending_groups(result, length: float) -> np.ndarray:
    """Per mode of a beam along its tool frame's x (LOCAL axes): 0 axial, 1 bending in x–y
    (tool moves along y and turns about z), 2 bending in x–z, 3 torsion."""
    t = np.asarray(result.tool_shapes) ** 2
    L2 = length * length
    g = np.vstack([t[0], t[1] + L2 * t[5], t[2] + L2 * t[4], L2 * t[3]])
    return np.argmax(g, axis=0)


#: Clamped-free Euler–Bernoulli beam: roots β_n L of cos βL cosh βL = −1.
BETA_L = np.array([1.8751040687119611, 4.6940911329741745, 7.8547574382376126])


def euler_bernoulli_cantilever(E, I, rho, A, L) -> np.ndarray:
    """First three bending frequencies [Hz]: ω_n = (β_n L)² √(EI / (ρ A L⁴))."""
    return BETA_L**2 * np.sqrt(E * I / (rho * A * L**4)) / (2 * np.pi)
