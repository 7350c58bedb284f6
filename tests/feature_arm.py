"""A hand-built spatial arm with every spec feature, for msa-against-vjm and peer checks (imported
by tests/test_msa_spatial.py).

Four joints (revolute z, revolute about a tilted and yawed frame's y, prismatic, revolute about
an oblique axis), joint origins off the previous link's centre line, every joint frame turned
by an ``rpy``, a link welded to another by a turned fixed joint (its beam given in its own
frame), a tool frame off the centre line and a frame in the middle of a link. The spec uses
every feature: tube, rectangle, box and circle sections, default and explicit ``y_axis``,
Timoshenko shear, bearings (tilt, radial, axial; a prismatic joint's tilt and radial), a
polyline, a base pedestal, and URDF masses with centres of mass off the beams.
"""

from __future__ import annotations

import stiffkit

URDF = """<?xml version="1.0"?>
<robot name="spatial_arm">
  <link name="base_link">
    <inertial><origin xyz="0.01 0 0.15"/><mass value="8.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="link1">
    <inertial><origin xyz="0.03 0.05 0.09" rpy="0.1 0 0.2"/><mass value="4.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.2 0.02 0.04"/><mass value="3.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/></inertial>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.01 0.05 0"/><mass value="1.5"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="link3b">
    <inertial><origin xyz="0.02 0.12 0.03"/><mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="link4">
    <inertial><origin xyz="0.04 0.03 0.12"/><mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.01 0.0 0.02"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="mid"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0.02 -0.01 0.35" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.06 0.12 0.18" rpy="0.4 -0.25 0.35"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="1"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.42 0.03 0.05" rpy="0.1 0.5 -0.3"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="1"/>
  </joint>
  <joint name="weld3" type="fixed">
    <parent link="link3"/><child link="link3b"/>
    <origin xyz="0.01 0.02 0.0" rpy="0.5 0.3 -0.2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link3b"/><child link="link4"/>
    <origin xyz="0.03 0.25 0.1" rpy="-0.3 0.2 0.6"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link4"/><child link="tool"/>
    <origin xyz="0.08 0.06 0.25" rpy="0.2 -0.4 0.9"/>
  </joint>
  <joint name="mid_joint" type="fixed">
    <parent link="link2"/><child link="mid"/>
    <origin xyz="0.2 0.05 0.03" rpy="0 0.3 0"/>
  </joint>
</robot>
"""

SPEC = """
[joints.j1]
stiffness = 2.0e5
tilt = 4.0e6
radial = 3.0e8
axial = 2.0e8

[joints.j2]
stiffness = 1.5e5

[joints.j3]
stiffness = 5.0e6               # N/m (prismatic)
tilt = 2.0e6
radial = 1.0e8

[joints.j4]
stiffness = 3.0e4
tilt = 1.0e6
axial = 5.0e7

[links.base_link]               # a pedestal up to j1
material = "steel"
section = { shape = "tube", outer_diameter = 0.12, wall = 0.006 }
points = [[0, 0, 0], [0.02, -0.01, 0.35]]
shear = true

[links.link1]                   # default beam to j2, default y (link frame)
material = "aluminium"
section = { shape = "rectangle", width = 0.05, height = 0.03 }
shear = true

[links.link2]                   # a polyline through the mid frame, explicit y
material = "steel"
section = { shape = "box", width = 0.06, height = 0.04, wall = 0.004 }
points = [[0, 0, 0], [0.2, 0.0, 0.0], [0.42, 0.03, 0.05]]
y_axis = [0, 0.3, 1]
shear = true

[links.link3b]                  # welded to link3 by a turned joint; beam in its own frame
material = "aluminium"
section = { shape = "rectangle", width = 0.04, height = 0.025 }
points = [[0, 0, 0], [0.03, 0.25, 0.1]]

[links.link4]                   # the tool frame lies off this centre line
material = "steel"
section = { shape = "box", width = 0.03, height = 0.05, wall = 0.003 }
points = [[0, 0, 0], [0.05, 0.03, 0.2]]
shear = true

[tip]
frame = "tool"
"""


def load(spec: str = SPEC):
    """The spatial arm with ``spec`` (TOML text)."""
    return stiffkit.load_robot(URDF, spec=stiffkit.StiffnessSpec.from_toml(spec))
