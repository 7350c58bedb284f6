"""Input validation of stiffkit.msa: clear InputError messages naming the bad input."""

import numpy as np
import pytest

from stiffkit.errors import InputError, StiffkitError
from stiffkit.msa import (
    Analysis,
    FrameElements,
    Joint,
    LoadCase,
    NodalLoad,
    Structure,
    Support,
    UniformLoad,
)

PROPS = dict(E=2e11, G=8e10, A=1e-4, Iy=1e-9, Iz=1e-9, J=2e-9)
NODES = [[0, 0, 0], [1, 0, 0], [1, 1, 0]]


def _frame(**overrides):
    props = {**PROPS, **overrides}
    return FrameElements([[0, 1], [1, 2]], **props)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"E": -1.0}, r"FrameElements.E \[Pa\] of element 0 is -1.0; it must be finite and > 0"),
        ({"A": [1e-4, 0.0]}, r"FrameElements.A \[m²\] of element 1 is 0.0"),
        ({"Iy": np.nan}, r"FrameElements.Iy"),
        ({"J": [1.0, 2.0, 3.0]}, r"one per element \(2,\)"),
    ],
)
def test_bad_section_properties(overrides, match):
    """Non-positive, non-finite or wrongly shaped properties name the property and element."""
    with pytest.raises(InputError, match=match):
        _frame(**overrides)


def test_unknown_node_index():
    """An element referring to a node that does not exist lists the valid range."""
    el = FrameElements([[0, 3]], **PROPS)
    with pytest.raises(
        InputError, match=r"element 0 refers to node\(s\) \[0, 3\]; valid node indices are 0..2"
    ):
        Structure(NODES, el)


def test_zero_length_element():
    """Coincident end nodes are a joint's business, not a beam's."""
    el = FrameElements([[0, 1]], **PROPS)
    with pytest.raises(InputError, match="element 0 .* has zero length"):
        Structure([[0, 0, 0], [0, 0, 0]], el)


def test_element_to_itself():
    """An element needs two different nodes."""
    with pytest.raises(InputError, match="connects node 1 to itself"):
        FrameElements([[1, 1]], **PROPS)


def test_reference_parallel_to_axis():
    """A reference vector along the element cannot define the local y axis."""
    el = FrameElements([[0, 1]], **PROPS, reference=[2.0, 0.0, 0.0])
    with pytest.raises(
        InputError, match="reference vector .* of element 0 is parallel to its axis"
    ):
        Structure(NODES, el)


def test_default_reference_for_vertical_members():
    """Without a reference vector, vertical members use global y (no parallel error)."""
    el = FrameElements([[0, 1]], **PROPS)
    s = Structure([[0, 0, 0], [0, 0, 2.0]], el, supports=[Support(0)])
    np.testing.assert_allclose(s.rotations[0], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)


def test_joint_errors():
    """Joint inputs: unknown kind, missing axis, spring on a weld, finite stiffness given for
    the released direction, nodes apart, unknown nodes."""
    with pytest.raises(InputError, match="valid kinds are weld, revolute, prismatic, spherical"):
        Joint(0, 1, "hinge")
    with pytest.raises(InputError, match="revolute joint needs axis"):
        Joint(0, 1, "revolute")
    with pytest.raises(InputError, match="a weld releases nothing"):
        Joint(0, 1, "weld", spring=10.0)
    with pytest.raises(
        InputError, match=r"rotational\[2\] is the direction a revolute joint releases"
    ):
        Joint(0, 1, "revolute", axis=[0, 0, 1], rotational=[np.inf, np.inf, 5.0])
    with pytest.raises(InputError, match="spring of a revolute joint must be one number >= 0"):
        Joint(0, 1, "revolute", axis=[0, 0, 1], spring=-3.0)
    with pytest.raises(InputError, match="couples node 2 to itself"):
        Joint(2, 2)
    with pytest.raises(InputError, match="the nodes are 1 m apart"):
        Structure(NODES, _frame(), joints=[Joint(0, 1)])
    with pytest.raises(InputError, match="joint 0: node_b 7 does not exist"):
        Structure(NODES, _frame(), joints=[Joint(0, 7)])
    with pytest.raises(InputError, match="not a rotation matrix"):
        Joint(0, 1, "weld", frame=np.diag([1.0, 1.0, -1.0]))


def test_support_and_load_errors():
    """Supports and loads name the bad node, element or DOF."""
    with pytest.raises(InputError, match="unknown DOF name 'uw'"):
        Support(0, ("ux", "uw"))
    with pytest.raises(
        InputError, match="Support.node 9 does not exist; valid node indices are 0..2"
    ):
        Structure(NODES, _frame(), supports=[Support(9)])
    with pytest.raises(InputError, match="six finite numbers"):
        NodalLoad(0, [1.0, 2.0])
    s = Structure(NODES, _frame(), supports=[Support(0)])
    analysis = Analysis(s)
    with pytest.raises(InputError, match="NodalLoad.node 5 does not exist"):
        analysis.solve(LoadCase.at_node(5, np.zeros(6)))
    with pytest.raises(
        InputError, match="UniformLoad on element 4: valid element indices are 0..1"
    ):
        analysis.solve(LoadCase(uniform=[UniformLoad(4, [0, 0, 1.0])]))
    with pytest.raises(InputError, match="'global' or 'local'"):
        UniformLoad(0, [0, 0, 1.0], axes="world")
    with pytest.raises(InputError, match="node 3 does not exist"):
        analysis.node_compliance(3)


def test_unknown_backend():
    """An unknown solver back-end lists the valid ones."""
    s = Structure(NODES, _frame(), supports=[Support(0)])
    with pytest.raises(
        InputError,
        match="unknown solver backend 'umfpack'; valid: auto, cholmod, pardiso, band, splu, dense",
    ):
        Analysis(s, backend="umfpack")


def test_errors_share_one_base_class():
    """Every error derives from StiffkitError (one except clause catches them all)."""
    with pytest.raises(StiffkitError):
        Structure(np.zeros((2, 2)))


def test_supports_on_one_node_combine():
    """Two supports on one node fix the union of their DOFs (a pin plus a rotation lock is a
    clamp); the mask of other nodes stays free."""
    s = Structure(NODES, _frame(), supports=[Support(0, "translations"), Support(0, ("rz",)),
                                             Support(2, "rotations"), Support(0, ("rx", "ry"))])
    np.testing.assert_array_equal(s.support_mask[0], [True] * 6)
    np.testing.assert_array_equal(s.support_mask[1], [False] * 6)
    np.testing.assert_array_equal(s.support_mask[2], [False] * 3 + [True] * 3)
