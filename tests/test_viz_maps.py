"""Maps and ellipsoids in the viewer's pictures: the robot stays in sight, the legend states
what the map file says, labels fit the view (offline viewer, no browser).

References: Pinocchio's forward kinematics (``pin.forwardKinematics``, computed here) for where
the robot is; the map file's own attributes for its method and frame; meshcat's camera (a
three.js PerspectiveCamera of 75° vertical field of view) for what is in view. The pictures
were also rendered with headless Chromium and looked at.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("meshcat", reason="install stiffkit[viz]")
pytest.importorskip("xarray", reason="install stiffkit[maps]")

from stiffkit.maps import SobolSampler, stiffness_map  # noqa: E402
from stiffkit.viz import Viewer  # noqa: E402
from stiffkit.viz.mapview import coverage, mean_spacing  # noqa: E402

Q_UR5 = np.radians([0.0, -69.0, 86.0, -109.0, -90.0, 0.0])
HALF_FOV = np.radians(37.5)  # meshcat's default camera: 75° vertical field of view


@pytest.fixture(scope="module")
def ur5_map(ur5, tmp_path_factory):
    """A 10,000-sample vjm map written to NetCDF (dense enough to hide the robot)."""
    out = tmp_path_factory.mktemp("viz_maps") / "ur5.nc"
    stiffness_map(ur5, SobolSampler(10_000, seed=1), method="vjm", out=out,
                  progress=False).close()
    return out


def _depth(points, toward_camera):
    d = np.asarray(toward_camera) / np.linalg.norm(toward_camera)
    return -(np.asarray(points).reshape(-1, 3) @ d)


def test_dense_map_is_cut_away_behind_the_robot(ur5, ur5_map):
    """Every drawn sample lies behind every joint of the robot (Pinocchio's forward kinematics)
    as the camera sees it; the legend says how many of the 10,000 samples are drawn and which.
    A sparse cloud hides nothing and is drawn whole."""
    from stiffkit.maps import load_map

    data = pin.Data(ur5.model)
    pin.forwardKinematics(ur5.model, data, Q_UR5)
    joints = np.array([m.translation for m in data.oMi[1:]])
    with Viewer(ur5, server=False) as v, load_map(ur5_map) as ds:
        v.show(Q_UR5, method="vjm")
        cloud = v.show_map(ds, "k_min")
        v.set_camera()
        toward = v.camera_position - v.camera_target
        assert np.min(_depth(cloud.positions, toward)) > np.max(_depth(joints, toward))
        assert 0 < len(cloud.values) < 10_000 == cloud.n_samples
        lines = [text for _, text in v.legend_items()]
        assert f"map: {len(cloud.values):,} of 10,000 samples drawn, behind the robot" \
            in " ".join(lines)
        sparse = v.show_map(positions=ds.position.values[:150], values=ds.k_min.values[:150],
                            index="k_min", unit="N/m")
    assert len(sparse.values) == 150 and sparse.drawn_label == ""
    assert coverage(ds.position.values[:150], sparse.point_size) < 0.5


def test_view_takes_method_and_frame_from_the_map(ur5, ur5_map, tmp_path, capsys):
    """`stiffkit view --map` of a vjm map at tool0 without --method: the scene is drawn with
    vjm and the map's legend line says 'vjm, frame tool0' (the file's attributes)."""
    from stiffkit import cli
    from stiffkit.maps import load_map

    with load_map(ur5_map) as ds:
        assert (ds.attrs["method"], ds.attrs["frame"]) == ("vjm", "tool0")
    out = tmp_path / "m.html"
    assert cli.main(["view", "ur5", "--q-deg", "0,-69,86,-109,-90,0", "--map", str(ur5_map),
                     "--html", str(out)]) == 0
    text = capsys.readouterr().out
    assert "map (vjm, frame tool0): k_min [N/m]" in text
    page = out.read_text(encoding="utf-8")
    assert "method vjm, frame tool0" in page  # the legend's title line (and the page title)


def test_labels_fit_the_view(ur5):
    """With the rotational ellipsoid and a wrench, every corner of every label sprite lies
    inside the camera's vertical field of view (the automatic camera fits them), for six
    seeded random configurations (before: up to 47° off the axis, outside the 37.5°)."""
    rng = np.random.default_rng(1)
    with Viewer(ur5, server=False) as v:
        for _ in range(6):
            ov = v.show(rng.uniform(-np.pi, np.pi, 6), rotational=True,
                        wrench=[0, 0, -100, 0, 0, 0])
            v.set_camera()
            cam, target = v.camera_position, v.camera_target
            forward = (target - cam) / np.linalg.norm(target - cam)
            right = np.cross(forward, [0.0, 0.0, 1.0])
            right /= np.linalg.norm(right)
            up = np.cross(right, forward)
            for label in ov.labels:
                w, h = v._label_scale(label)[:2]
                for sx in (-0.5, 0.5):
                    for sy in (-0.5, 0.5):
                        corner = label.position + sx * w * right + sy * h * up - cam
                        angle = np.arctan2(abs(corner @ up), corner @ forward)
                        assert corner @ forward > 0 and angle < HALF_FOV, (label.text, angle)


def test_rotational_ellipsoid_leaves_the_tool_visible(ur5):
    """The rotational ellipsoid is drawn as its three principal sections (lines), not a
    surface around the tool; the translational one keeps its translucent surface."""
    with Viewer(ur5, server=False) as v:
        ov = v.show(Q_UR5, rotational=True)
        tree = v.window._tree["meshcat"]["stiffkit"]["ellipsoid"]
        assert set(tree["rotation"]) == {"rings", "axes"}
        assert "surface" in tree["translation"] and "rings" not in tree["translation"]
    styles = {e.name: e.style for e in ov.ellipsoids}
    assert styles == {"ellipsoid/translation": "surface", "ellipsoid/rotation": "rings"}


def test_mean_spacing_of_a_grid():
    """A regular n×n×n grid of pitch h has mean spacing h·(n-1)/n (its box is (n-1)h wide);
    a flat n×n grid the same in two dimensions."""
    h, n = 0.05, 10
    g = np.stack(np.meshgrid(*[np.arange(n) * h] * 3), axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(mean_spacing(g), h * (n - 1) / n, rtol=1e-12)
    flat = g[g[:, 2] == 0]
    np.testing.assert_allclose(mean_spacing(flat), h * (n - 1) / n, rtol=1e-12)
