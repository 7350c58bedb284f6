"""A spatial test arm with offsets, tilted axes, a prismatic joint, bearings, polyline links and
rectangular, box and tube sections (shared by the components and link-matrix tests)."""

from __future__ import annotations

import stiffkit

URDF = """<robot name="spatial">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.02 -0.03 0.1" rpy="0.1 -0.2 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.05 0.02 0.2"/><mass value="3.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.1 0.12 0.4" rpy="0.4 0.2 -0.1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0.01"/><mass value="2.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.45 0.03 -0.02" rpy="0 0.3 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="1" velocity="1"/></joint>
  <link name="l3"><inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.3 0 0.05" rpy="-0.3 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l4"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="flange" type="fixed"><parent link="l4"/><child link="tool"/>
    <origin xyz="0.12 0.04 -0.03" rpy="0.2 0.1 0.7"/></joint>
  <link name="tool"/>
</robot>"""

SPEC = """
[joints.j1]
stiffness = 4.0e4
tilt = 2.0e6
radial = 5.0e7
axial = 8.0e7
[joints.j2]
stiffness = 2.5e4
tilt = 1.0e6
radial = 3.0e7
[joints.j3]
stiffness = 2.0e6
tilt = 5.0e5
radial = 2.0e7
[joints.j4]
stiffness = 5.0e3
[links.l1]
material = "steel"
section = { shape = "rectangle", width = 0.04, height = 0.07 }
points = [[0, 0, 0], [0.05, 0.0, 0.2], [0.1, 0.12, 0.4]]
y_axis = [0, 1, 0]
[links.l2]
material = "aluminium"
section = { shape = "box", width = 0.05, height = 0.08, wall = 0.005 }
shear = true
[links.l3]
material = "steel"
section = { shape = "tube", outer_diameter = 0.04, wall = 0.004 }
[links.l4]
material = "aluminium"
section = { shape = "rectangle", width = 0.03, height = 0.02 }
[tip]
frame = "tool"
"""


def spatial_arm(spec: str = SPEC):
    """The arm with ``spec`` (TOML text)."""
    return stiffkit.load_robot(URDF, stiffkit.StiffnessSpec.from_toml(spec))
