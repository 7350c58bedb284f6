r"""Matrix structural analysis (MSA): 3D frames with joints, solved on sparse matrices.

A standalone core that knows nothing about robots or Pinocchio (Gonçalves et al. 2016,
eqs. 29–33). Units are SI (m, rad, N, N·m, Pa); every node has six DOFs
``[ux, uy, uz, rx, ry, rz]`` ([linear; angular], global axes).

* :class:`Structure` — nodes [m], :class:`FrameElements` (3D Euler–Bernoulli beams, or
  Timoshenko with shear areas), :class:`Joint` (weld, revolute, prismatic, spherical between
  coincident nodes; rigid directions are exact constraints, not penalty springs),
  :class:`Support`.
* :class:`LoadCase` — :class:`NodalLoad` wrenches [N, N·m] and :class:`UniformLoad` [N/m].
* :class:`Analysis` — assembles (vectorised, chunk by chunk), eliminates constraints exactly,
  factorises once (LAPACK's banded Cholesky for slender structures, a sparse Cholesky or
  SuperLU for compact ones; see :mod:`stiffkit.msa.backends`);
  ``solve`` / ``solve_many`` give :class:`StaticResult`; ``node_compliance(node)`` gives the
  6×6 compliance at a node. A mechanism raises :class:`~stiffkit.errors.SingularStructure`
  naming the free DOFs.
* :func:`subdivide` meshes every beam into N elements (FEA style); :func:`element_shape`
  interpolates an element between its nodes (:mod:`stiffkit.msa.mesh`).

Example — the planar 2R arm of Gonçalves et al. (2016) at θ = (90°, −90°)::

    import numpy as np
    from stiffkit.msa import Analysis, FrameElements, Joint, LoadCase, Structure, Support

    d, L = 0.005, 0.3                       # 5 mm steel rods, 0.3 m long [m]
    I = np.pi * d**4 / 64                   # [m⁴]
    rods = FrameElements([[1, 2], [3, 4]], E=2e11, G=7.7e10, A=np.pi * d**2 / 4,
                         Iy=I, Iz=I, J=2 * I)
    nodes = [[0, 0, 0], [0, 0, 0], [0, L, 0], [0, L, 0], [L, L, 0]]  # joints: coincident pairs
    joints = [Joint(a, b, "revolute", axis=[0, 0, 1], spring=1000.0) for a, b in [(0, 1), (2, 3)]]
    analysis = Analysis(Structure(nodes, rods, joints=joints, supports=[Support(0)]))
    result = analysis.solve(LoadCase.at_node(4, [1.0, 0, 0, 0, 0, 0]))  # Fx = 1 N at the tip
    result.displacements[4]                 # [m, rad]: δx = 1.557e-3, δy = −2.290e-3, φz = −7.63e-3
    analysis.node_compliance(4)             # 6×6 [m/N, m/(N·m); rad/N, rad/(N·m)]
"""

from .analysis import Analysis, solve
from .dofs import DOF_NAMES, dof_label
from .elements import FrameElements
from .joints import JOINT_KINDS, Joint, frame_from_axis
from .loads import LoadCase, NodalLoad, UniformLoad
from .mesh import element_shape, subdivide
from .results import StaticResult
from .solver import available_backends
from .structure import Structure, Support

__all__ = [
    "Analysis",
    "DOF_NAMES",
    "FrameElements",
    "JOINT_KINDS",
    "Joint",
    "LoadCase",
    "NodalLoad",
    "StaticResult",
    "Structure",
    "Support",
    "UniformLoad",
    "available_backends",
    "dof_label",
    "element_shape",
    "frame_from_axis",
    "solve",
    "subdivide",
]
