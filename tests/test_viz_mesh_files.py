"""A saved scene carries no local file: meshes only from the robot's folders, re-encoded.

The page is scanned after decoding its base64 scene commands (the commands are msgpack blobs;
before this check raw mesh files went in byte for byte, comments included).
"""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest

import stiffkit

pytest.importorskip("meshcat", reason="install stiffkit[viz]")

SECRET = "SECRET_OUTSIDE_MARKER"
ODD = 0.123457  # a coordinate only the outside mesh has

OBJ = """# {marker}
v 0 0 0
v 0.1 0 0
v 0 0.1 0
v 0 0 0.1
f 1 2 3
f 1 2 4
f 1 3 4
f 2 3 4
"""
OUTSIDE_OBJ = f"""# {SECRET}
v 0 0 0
v {ODD} 0 0
v 0 {ODD} 0
f 1 2 3
"""
STL = """solid {marker}
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.1 0 0
vertex 0 0.1 0
endloop
endfacet
endsolid {marker}
"""
DAE = """<?xml version="1.0" encoding="utf-8"?>
<!-- {marker} -->
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="t"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#t"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""
LINKS = ["base", "l1", "l2", "l3", "l4", "l5", "l6", "tip"]


def _urdf(secret_abs: str) -> str:
    meshes = {
        "base": "meshes/part.obj",                         # inside, relative
        "l1": 'meshes/part.stl" scale="2 2 2',             # inside, scaled
        "l2": "package://robot/meshes/part.dae",           # inside, through package_dirs
        "l3": secret_abs,                                  # absolute path
        "l4": "file://" + secret_abs,                      # file:// URI
        "l5": "../secret/private.obj",                     # '..' out of the URDF's folder
        "l6": "package://robot/../secret/private.obj",     # '..' out of the package
        "tip": "meshes/link.obj",                          # symlink to the outside file
    }
    links = "".join(f'<link name="{n}"><visual><geometry><mesh filename="{m}"/></geometry>'
                    f"</visual></link>\n" for n, m in meshes.items())
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="{a}"/><child link="{b}"/>'
        f'<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>\n'
        for i, (a, b) in enumerate(zip(LINKS[:-1], LINKS[1:], strict=True)))
    return f'<robot name="leaky">\n{links}{joints}</robot>\n'


@pytest.fixture
def leaky(tmp_path):
    """A robot folder whose URDF points at a private file five ways."""
    robot_dir, secret = tmp_path / "robot", tmp_path / "secret"
    (robot_dir / "meshes").mkdir(parents=True)
    secret.mkdir()
    (secret / "private.obj").write_text(OUTSIDE_OBJ)
    (robot_dir / "meshes" / "part.obj").write_text(OBJ.format(marker="INSIDE_OBJ_MARKER"))
    (robot_dir / "meshes" / "part.stl").write_text(STL.format(marker="INSIDE_STL_MARKER"))
    (robot_dir / "meshes" / "part.dae").write_text(DAE.format(marker="INSIDE_DAE_MARKER"))
    (robot_dir / "meshes" / "link.obj").symlink_to("../../secret/private.obj")
    (robot_dir / "arm.urdf").write_text(_urdf(str(secret / "private.obj")))
    (robot_dir / "arm.stiffness.toml").write_text(
        "".join(f"[joints.j{i}]\nstiffness = 1e4\n" for i in range(len(LINKS) - 1))
        + '[tip]\nframe = "tip"\n')
    return stiffkit.load_robot(robot_dir / "arm.urdf", package_dirs=[robot_dir])


def _scene_bytes(page: str) -> bytes:
    return b"".join(base64.b64decode(b) for b in re.findall(r'stiffkit_cmd\("([^"]*)"\)', page))


def _page(robot, **kwargs):
    from stiffkit.viz import Viewer

    with Viewer(robot, server=False, **kwargs) as v:
        v.display(np.zeros(robot.nq))
        return v.static_html(), v


def test_page_carries_no_file_bytes_and_nothing_from_outside(leaky):
    from stiffkit.viz.mesh_files import OutsideMeshWarning

    with pytest.warns(OutsideMeshWarning) as rec:
        page, viewer = _page(leaky)
    data = page.encode() + _scene_bytes(page)
    for marker in (SECRET, "INSIDE_OBJ_MARKER", "INSIDE_STL_MARKER", "INSIDE_DAE_MARKER"):
        assert marker.encode() not in data, marker
    assert np.float32(ODD).tobytes() not in data  # not even re-encoded
    message = str(rec[0].message)
    assert message.startswith("5 mesh file(s) of 'leaky'")
    for uri in ("/secret/private.obj (an absolute path)", "file://",
                "../secret/private.obj → ", "package://robot/../secret/private.obj",
                "meshes/link.obj → ", "(a symbolic link to a file outside)",
                "--allow-outside-meshes"):
        assert uri in message, uri
    drawn = {o.name for o in viewer.visual_model.geometryObjects}
    assert {"base_0", "l1_0", "l2_0"} <= drawn and not drawn & {"l3_0", "l5_0", "tip_0"}


def test_opt_in_draws_outside_meshes_re_encoded(leaky, recwarn):
    """allow_outside_meshes=True draws the outside file's triangles, still not its bytes."""
    page, _ = _page(leaky, allow_outside_meshes=True)
    data = _scene_bytes(page)
    assert SECRET.encode() not in data
    assert data.count(np.float32(ODD).tobytes()) == 2 * 5  # two vertices, five links


def test_mesh_scale_is_drawn_once(leaky):
    """The STL scaled by 2 in the URDF: its re-encoded vertices carry the scale (0.2 m, from
    the file's 0.1 m) and its node's transform does not scale again."""
    import warnings

    from stiffkit.viz import Viewer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with Viewer(leaky, server=False) as v:
            obj = v.visual_model.geometryObjects[v.visual_model.getGeometryId("l1_0")]
            np.testing.assert_allclose(obj.geometry.vertices().max(axis=0), [0.2, 0.2, 0.0])
            placements = v._joint_placements(np.zeros(leaky.nq))
            T = v._robot_transforms("robot", v.visual_model, placements)
            M = T["stiffkit/robot/visuals/l1_0"]
            np.testing.assert_allclose(np.linalg.norm(M[:3, :3], axis=0), 1.0, rtol=1e-12)


def test_mesh_roots(leaky, tmp_path, monkeypatch):
    """Roots: the URDF's folder, package_dirs, ROS package paths; example-robot-data's own
    folder instead of the share folder it is found from."""
    from stiffkit.viz.mesh_files import locate_mesh, mesh_roots

    pkg = tmp_path / "ros" / "my_pkg" / "meshes"
    pkg.mkdir(parents=True)
    (pkg / "m.obj").write_text(OBJ.format(marker="ros"))
    assert locate_mesh("package://my_pkg/meshes/m.obj", leaky.source).path is None
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    found = locate_mesh("package://my_pkg/meshes/m.obj", leaky.source)
    assert found.path == (pkg / "m.obj").resolve() and found.outside is None
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    share = tmp_path / "install" / "share" / "my_pkg" / "meshes"
    share.mkdir(parents=True)
    (share / "m.obj").write_text(OBJ.format(marker="ament"))
    assert locate_mesh("package://my_pkg/meshes/m.obj", leaky.source).path == share / "m.obj"
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    ur5 = stiffkit.load_robot("ur5")
    roots = mesh_roots(ur5.source)
    erd = next(p for p in ur5.source.path.parents if p.name == "example-robot-data")
    assert erd in roots and erd.parent not in roots
    assert not stiffkit.load_robot("ur5").missing_meshes


def test_view_command_html_skips_and_names_outside_meshes(leaky, tmp_path, capsys):
    """`stiffkit view ... --html --package-dir DIR`: the warning is one line on standard error,
    the page holds no marker; --allow-outside-meshes draws them."""
    from stiffkit.cli import main

    urdf, robot_dir = str(leaky.source.path), str(leaky.source.path.parent)
    out = tmp_path / "scene.html"
    argv = ["view", urdf, "--q", ",".join(["0"] * leaky.nq), "--html", str(out),
            "--package-dir", robot_dir]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "stiffkit: warning: 5 mesh file(s) of 'leaky' lie outside" in err
    data = _scene_bytes(out.read_text())
    assert SECRET.encode() not in data and np.float32(ODD).tobytes() not in data
    assert main([*argv, "--allow-outside-meshes"]) == 0
    assert "lie outside" not in capsys.readouterr().err
    data = _scene_bytes(out.read_text())
    assert SECRET.encode() not in data and np.float32(ODD).tobytes() in data
