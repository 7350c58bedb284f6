"""The compliance budget explains the deflection that is printed, self-weight included."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

import stiffkit
from stiffkit.budget import compliance_budget
from stiffkit.cli import main

Q_DEG = [0, -70, 90, -110, -90, 0]


def test_gravity_budget_joint_parts_are_pinocchio_gravity_torques(ur5, rng):
    """Method joints under lumped self-weight: joint i moves the frame by J_i c_i τ_i with
    τ = −g(q), g from Pinocchio's computeGeneralizedGravity (RNEA, independent of stiffkit's
    load code); the parts add up to the printed deflection and their shares of the translation
    to 1. Before, every part was zero (the tip wrench is zero)."""
    q = rng.uniform(-2, 2, 6)
    d = stiffkit.deflection(ur5, q, gravity="lumped")
    b = compliance_budget(d)
    model, data = ur5.model, ur5.model.createData()
    tau = -pin.computeGeneralizedGravity(model, data, q)
    J = pin.computeFrameJacobian(model, data, q, model.getFrameId("tool0"),
                                 pin.LOCAL_WORLD_ALIGNED)
    c = 1.0 / ur5.joint_stiffness
    for e in b.entries:
        i = ur5.joint_names.index(e.name.removeprefix("joint "))
        np.testing.assert_allclose(e.deflection, J[:, i] * c[i] * tau[i], rtol=1e-10,
                                   atol=1e-15)
    np.testing.assert_allclose(sum(e.deflection for e in b.entries), d.displacement,
                               rtol=1e-12, atol=1e-18)
    assert sum(e.displacement_share for e in b.entries) == pytest.approx(1.0, rel=1e-12)
    assert all(e.energy_share is None for e in b.entries)
    assert max(abs(e.displacement_share) for e in b.entries) > 0.1


@pytest.mark.parametrize("wrench", [None, [10.0, 0.0, -30.0, 0.0, 1.0, 0.0]])
def test_vjm_gravity_budget_adds_up_in_both_frames(ur5, rng, wrench):
    """Method vjm, distributed self-weight (and a wrench), the UR5 spec's joints and beams: the
    parts of every element (each carrying the loads beyond it) add up to the deflection, in
    world-aligned and in local axes."""
    q = rng.uniform(-2, 2, 6)
    for rf in ("LOCAL_WORLD_ALIGNED", "LOCAL"):
        d = stiffkit.deflection(ur5, q, wrench, gravity="distributed", method="vjm",
                                reference_frame=rf)
        b = compliance_budget(d)
        assert {e.kind for e in b.entries} == {"joint", "link"}
        assert any(e.kind == "link" and np.any(e.deflection) for e in b.entries)
        np.testing.assert_allclose(sum(e.deflection for e in b.entries), d.displacement,
                                   rtol=1e-10, atol=1e-16)


def test_cli_budget_under_gravity_is_not_all_zero(capsys):
    """`--gravity distributed --budget` (the README's command): the budget's parts add up to
    the deflection printed above it."""
    code = main(["stiffness", "ur5", "--q-deg", ",".join(map(str, Q_DEG)), "--method", "vjm",
                 "--gravity", "distributed", "--budget", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    parts = np.array([e["deflection"] for e in out["budget"]])
    np.testing.assert_allclose(parts.sum(axis=0), out["deflection"], rtol=1e-10, atol=1e-16)
    assert np.abs(parts[:, 2]).max() > 0.1 * abs(out["deflection"][2])
    main(["stiffness", "ur5", "--q-deg", ",".join(map(str, Q_DEG)), "--method", "vjm",
          "--gravity", "distributed", "--budget"])
    text = capsys.readouterr().out
    assert "under self-weight (distributed)" in text and "δp %" in text
