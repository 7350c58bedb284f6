"""The outer layers of modal analysis: maps, the command line, meshcat mode shapes.

Independent sources: single ``modal`` calls (the batched map kernel), the modes' tool twists
``J φ`` (the ghost's forward kinematics, to first order), the CLI's JSON against the API.
"""

import json

import numpy as np
import pytest

import stiffkit
from stiffkit.cli import main
from stiffkit.modal import first_frequency_map, modal

UR5_Q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])


def test_frequency_map_equals_single_calls(ur5, rng):
    """Every sample of the batched joints map (and of a small vjm map) equals modal() and
    lowest_along() at that configuration; with stiffness=True the compliance is the stiffness
    map's."""
    q = rng.uniform(-3, 3, (40, 6))
    ds = first_frequency_map(ur5, q, stiffness=True, chunk=16)
    assert ds.first_frequency.attrs["units"] == "Hz"
    for i in (0, 7, 39):
        r = modal(ur5, q[i])
        np.testing.assert_allclose(ds.first_frequency.values[i], r.first_frequency, rtol=1e-12)
        for a in "xyz":
            np.testing.assert_allclose(ds[f"first_frequency_{a}"].values[i],
                                       r.lowest_along(a), rtol=1e-12)
        np.testing.assert_array_equal(
            ds.compliance.values[i], stiffkit.cartesian_stiffness(ur5, q[i]).compliance)
    v = first_frequency_map(ur5, q[:3], method="vjm", directions=False, payload=2.0)
    assert "first_frequency_x" not in v and v.attrs["payload"] == 2.0
    np.testing.assert_allclose(v.first_frequency.values[1],
                               modal(ur5, q[1], method="vjm", payload=2.0).first_frequency,
                               rtol=1e-12)


def test_frequency_indices_in_map_summaries(ur5):
    from stiffkit.maps import SobolSampler, map_summary

    ds = first_frequency_map(ur5, SobolSampler(64, seed=3))
    table = map_summary(ds)
    assert list(table.index) == ["first_frequency", "first_frequency_x", "first_frequency_y",
                                 "first_frequency_z"]
    assert set(table.unit) == {"Hz"} and table.loc["first_frequency", "n_finite"] == 64
    assert np.all(ds.first_frequency_x.values >= ds.first_frequency.values)


def test_map_kernel_without_frequencies_is_unchanged(ur5, rng):
    """The stiffness map's kernel gives the same arrays as before when frequencies are off."""
    from stiffkit.maps.compute import MapKernel, compute_block

    q = rng.uniform(-2, 2, (5, 6))
    out = compute_block(ur5, q, MapKernel("joints", "tool0"))
    assert "first_frequency" not in out and out["compliance"].shape == (5, 6, 6)
    both = compute_block(ur5, q, MapKernel("joints", "tool0", frequencies=True))
    np.testing.assert_array_equal(both["compliance"], out["compliance"])


def test_cli_modal_json_matches_the_api(capsys, tmp_path):
    png = tmp_path / "bode.png"
    code = main(["modal", "ur5", "--q", ",".join(map(str, UR5_Q)), "--method", "vjm",
                 "--modes", "4", "--damping", "0.03", "--frf", "2:500", "--plot", str(png),
                 "--json"])
    assert code == 0 and png.stat().st_size > 10_000
    out = json.loads(capsys.readouterr().out)
    r = modal(stiffkit.load_robot("ur5"), UR5_Q, method="vjm", damping=0.03)
    np.testing.assert_allclose(out["frequencies_hz"], r.frequencies[:4], rtol=1e-12)
    assert out["normalisation"].startswith("unit modal mass")
    H = r.frequency_response(fmin=2, fmax=500, n=400)
    k, f = H.min_dynamic_stiffness("z")
    assert out["frf"]["min_dynamic_stiffness"]["z"] == {"min_dynamic_stiffness_n_per_m": k,
                                                         "at_hz": f}


def test_cli_modal_table_and_errors(capsys):
    assert main(["modal", "fanuc_r2000ic", "--q-deg", "0,10,-20,0,30,0", "--modes", "3"]) == 0
    text = capsys.readouterr().out
    assert "f [Hz]" in text and "unit modal mass" in text and text.count("\n") >= 6
    for argv, msg in (
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--frf", "1:100"], "needs damping"),
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--frf", "100:1", "--damping", "0.02"],
             "empty or negative"),
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--frf", "1-100", "--damping", "0.02"],
             "FMIN:FMAX"),
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--plot", "x.png"], "give --frf"),
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--damping", "0"], "not a damping ratio"),
            (["modal", "ur5"], "exactly one of --q"),
            (["modal", "ur5", "--q-deg", "0,0,0,0,0,0", "--modes", "0"], "--modes")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("stiffkit: error: ") and msg in err and err.count("\n") == 1


@pytest.mark.parametrize("method", ["joints", "vjm", "msa"])
def test_mode_ghost_moves_like_the_tool_shape(ur5, method):
    """At a small amplitude ε the ghost's tool point moves by ε · t_r (the mode's tool twist
    J φ_r), to first order, for every method; the default amplitude moves the ghost by 8 % of
    the reach."""
    from stiffkit.modal.viz import REACH_FRACTION, _max_motion, mode_overlay

    r = modal(ur5, UR5_Q, method=method)
    state = stiffkit.KinematicState(ur5, UR5_Q)
    p0 = state.frame_placement("tool0").translation
    for mode in (0, 2):
        t = r.tool_shapes[:3, mode]
        eps = 1e-4 / np.abs(r.shapes[:, mode]).max()
        g = mode_overlay(ur5, r, mode, amplitude=eps)
        np.testing.assert_allclose(g.frame_placement[:3, 3] - p0, eps * t,
                                   atol=1e-3 * eps * np.linalg.norm(t))
        a = mode_overlay(ur5, r, mode).exaggeration
        np.testing.assert_allclose(_max_motion(ur5, r, mode, a),
                                   REACH_FRACTION * ur5.length_scale, rtol=1e-3)


def test_show_mode_static_html(tmp_path):
    """The mode in meshcat: the frequency in the legend, the animation in the static page
    (the FANUC model draws simple shapes: a light page)."""
    pytest.importorskip("meshcat")
    import umsgpack

    from stiffkit.modal import show_mode
    from stiffkit.viz import Viewer

    fanuc = stiffkit.load_robot("fanuc_r2000ic")
    r = modal(fanuc, np.radians([0, 20, -10, 0, 30, 0]), damping=0.03)
    with Viewer(fanuc, server=False) as v:
        ov = show_mode(v, r, 1, frames=6)
        html = v.static_html()
        path = v.save_html(tmp_path / "mode.html")
        kinds = [umsgpack.unpackb(c)["type"] for c in v.window.commands()]
        with pytest.raises(stiffkit.InputError, match="mode 6 does not exist"):
            show_mode(v, r, 6)
    assert kinds[-1] == "set_animation"  # the swinging ghost is part of the static page
    assert f"mode 2: {r.frequencies[1]:.4g} Hz" in ov.legend[0][1]
    assert f"mode 2: {r.frequencies[1]:.4g} Hz" in html and path.stat().st_size > 1e4
    assert ov.ghost is not None and ov.labels[0].text == f"f2 = {r.frequencies[1]:.4g} Hz"
