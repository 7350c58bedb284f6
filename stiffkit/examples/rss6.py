r"""The 6-RSS parallel robot of Gonçalves, Carbone, Carvalho & Ceccarelli (2016), §3.2.

What the paper gives (§3.2.1, §3.2.3, eq. 57): six legs R–S–S between a base and a platform;
the R joints (actuators) are blocked; arm and forearm are 0.3 m long, solid steel rods of
5 mm diameter (E = 2e11 Pa, G = 0.8e11 Pa); the two R joints of a pair and the two platform S
joints of a pair are 0.076 m apart (``|b1b2| = |p1p2| = 0.076 m``); the S joints are free in
rotation (eq. 57: ``k_a = 0``) and rigid in translation (``k_l = 2e11 N/m``, rigid next to the
rods); the load acts at the platform centre (node 4); Table V is at ``α1 = … = α6 = 0``. The
layout is described in words only: "the R-joint is on the reference frames, two joints by
axis", and a platform "consisting in a virtual cube where the S-joints are tied on the center
of its faces [by] three crossed segments".

Geometry stiffkit assumes (not in the paper; every choice is a parameter of :class:`RSS6`)
------------------------------------------------------------------------------------------
1. *Cube-corner base.* The two R joints of pair ``k`` (``k = 0, 1, 2``: legs 1–2, 3–4, 5–6)
   lie on base axis ``e_k`` (x, y, z) and turn about it ("two joints by axis"), at
   ``b = (c ∓ s) e_k``, ``s = 0.076/2`` m.
2. *Arms at α = 0* point along the next axis, ``e_{k+1}`` (x → y → z → x): ``a = b + L e_{k+1}``.
3. *Platform*: three crossed segments of 0.076 m through the centre ``H``, segment ``k``
   parallel to ``e_k``, so its S joints ``p = H ∓ s e_k`` are the face centres of a cube of side
   0.076 m. With equal base and platform spacings each leg pair is then a parallelogram (our
   reading of why the paper states ``|b1b2| = |p1p2|``).
4. *Home pose*: at α = 0 each forearm is normal to its arm and to its R axis (the legs'
   best force transmission, farthest from the serial singularity arm ∥ forearm). With
   ``L_arm = L_forearm = L`` this fixes ``c = L`` = :attr:`RSS6.base_offset` = 0.3 m and
   ``H = (L, L, L)``: arms and forearms are edges of a 0.3 m cube whose far corner is the
   platform centre. In general ``H = (h, h, h)`` with ``h`` from the loop closure
   ``|p − a| = L_forearm`` (:func:`platform_height`), so other ``c`` can be studied.

What was chosen by comparing with Table V, and what was not. Taken from the paper without
looking at Table V: the lengths, spacings, rod section and moduli, the load point, and the
reading (1)–(3) of its layout in words. Chosen by comparing with Table V — three discrete
choices, each consistent with the paper's text but decided by the comparison:

- the base offset ``c`` (the paper gives none): ``c = 0.15`` m was tried first; a sweep of
  ``c`` (notebooks/validation_rss6) showed a welded frame approaching Table V near ``c = L``,
  which is also the value the home-pose assumption (4) gives;
- *welded* S joints: arm, forearm and platform rod share one node at each S point, as the
  paper's 19-node, 18-element MSA model (§3.2.3) implies, although its eq. 57 states the S
  joints free (``k_a = 0``);
- a platform of the same 5 mm rods (:func:`structure` with ``platform="rods"``), not a rigid one.

No continuous parameter was adjusted to make digits agree. With the three choices the frame
(:func:`structure` with ``s_joints="weld", platform="rods"``) reproduces every printed digit of
Table V's MSA column, and none of the alternatives does: ``c`` 0.1 mm away from ``L``, a rigid
platform or free S joints each miss by several printed units (tests/test_rss6.py checks both).
So Table V describes that welded frame, not free S joints; the bundled model keeps the free S
joints of eq. 57 and is 3.38 times softer along the load (see the notebook).

The layout is invariant under ``R₃``, the rotation by 120° about the diagonal ``(1, 1, 1)``
(:func:`symmetry_rotation`, the cyclic permutation x → y → z), which maps leg ``i`` onto leg
``i + 2``: the response to ``F_y`` is the response to ``F_x`` permuted cyclically, as in
Table V (a planar base with 120° symmetry about z would not make ``F_z`` equivalent to ``F_x``).
All arms turn the same way round the diagonal, so the robot is chiral (no mirror symmetry).

How the mechanics become a stiffkit model (URDF tree + spec closures)
---------------------------------------------------------------------
A URDF is a tree, a stiffkit joint stiffness must be positive or ``inf`` (never free), and
spec closures are weld, revolute or spherical. Every tree body is tied to its parent in at
least five directions, but only the arms have a rigid connection in the real robot (the blocked
R joint); forearms and platform touch their neighbours through S joints only. So the tree needs
joints that do not exist physically, and they cannot be exactly free. The model:

- ``base_link`` → ``leg{i}_r`` (revolute about ``e_k``, ``stiffness = inf``: blocked) →
  ``leg{i}_arm`` (beam from ``b`` to ``a``);
- arm → ``leg{i}_u1``, ``leg{i}_u2`` (revolutes at ``a`` about ``e_k`` and ``e_{k+1}``: a
  universal joint) → ``leg{i}_forearm`` (beam from ``a`` to ``p``);
- leg 1 only: forearm → ``leg1_s1``, ``leg1_s2``, ``leg1_s3`` (revolutes about x, y, z at
  ``p1``: a spherical joint) → ``platform`` (rigid; frames ``platform_centre`` at ``H``, the
  result frame, and ``platform_p{i}`` at the six S points);
- legs 2–6: spec closures ``type = "spherical"`` between ``leg{i}_forearm_end`` and
  ``platform_p{i}`` (exactly free in rotation, exactly rigid in translation).

Each leg is thus S–U instead of S–S. The universal joint locks one rotation, about
``e_k × e_{k+1} = e_{k+2}``, which is not normal to the forearm, so the forearm cannot spin
about its own axis (in an S–S leg that spin is a zero-stiffness mechanism: the structure would
be singular). It carries no load: the universal joint can transmit a moment along ``e_{k+2}``
only, the forearm's equilibrium (its end forces act at the two joint centres) needs that moment
normal to the forearm, and ``e_{k+2}`` is not, so the moment is zero. The forearm stays a
two-force member and the platform compliance is the S–S one.

The 15 passive revolutes (U joints and leg 1's S joint) are free: ``stiffness = "free"`` in the
spec (:attr:`RSS6.free_stiffness` = 0; a positive value writes that spring instead).
tests/test_rss6.py compares the bundled model with two structures built by hand and with the
closed form below.

Use ``method="msa"``: the Jacobian methods (``joints``, the default, and ``vjm``) see the tree
only; with free joints they refuse (NotImplementedMethod) rather than ignore the loops.

Closed form (independent of MSA)
--------------------------------
Each S–S leg is one elastic constraint along its forearm's unit vector ``n``: the arm is a
cantilever clamped at its blocked R joint and loaded at its tip through the S centre, so the
leg's stiffness is ``k = 1 / (nᵀ C_a n + L_f / (E A))``, ``C_a`` the arm-tip translational
compliance (``L³/3EI`` across, ``L/EA`` along the arm). The rigid platform has, at ``H``,

.. math:: K = \sum_i k_i\, \hat s_i \hat s_i^T, \qquad
          \hat s_i = \begin{bmatrix} n_i \\ (p_i - H) \times n_i \end{bmatrix}

(:func:`closed_form_compliance`). The two legs of a pair are parallel with offsets ``∓s e_k``
from ``H``, so their force–moment cross terms cancel: ``C`` has no force–rotation coupling at
the centre, for every ``c``. At the home pose (4), ``n ⊥`` arm and the forearm lines are the
cube's edges, so ``C = diag(I/2k, I/(2k s²))`` with ``k = 1/(L³/3EI + L/EA)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import positive_number
from ..errors import InputError

__all__ = [
    "RSS6",
    "TABLE_V",
    "TABLE_VI",
    "TABLE_VI_LOADS",
    "Geometry",
    "geometry",
    "platform_height",
    "symmetry_rotation",
    "closed_form_compliance",
    "structure",
    "urdf",
    "spec_toml",
]

#: Gonçalves et al. (2016) Table V, as transcribed in the seed: displacements of node 4 (the
#: platform centre) at α1..α6 = 0 [m, rad], ``(δx, δy, δz, φx, φy, φz)``, for the external
#: force ``F_e`` [N] with ``M_e = 0`` in every row. The table has no torque cases.
TABLE_V: dict[str, dict] = {
    "F=(10,0,0)": {
        "force": (10.0, 0.0, 0.0),
        "MSA": (0.002168, -0.000532, -0.000532, 0.000857, 0.001701, -0.005384),
        "FEA": (0.002173, -0.000534, -0.000534, 0.000854, 0.001727, -0.005378),
    },
    "F=(0,10,0)": {
        "force": (0.0, 10.0, 0.0),
        "MSA": (-0.000532, 0.002168, -0.000532, -0.005384, 0.000857, 0.001701),
        "FEA": (-0.000534, 0.002173, -0.000534, -0.005378, 0.000854, 0.001727),
    },
    "F=(0,0,10)": {
        "force": (0.0, 0.0, 10.0),
        "MSA": (-0.000532, -0.000532, 0.002168, 0.001701, -0.005384, 0.000857),
        "FEA": (-0.000534, -0.000534, 0.002173, 0.001727, -0.005378, 0.000854),
    },
    "F=(10,10,10)": {
        "force": (10.0, 10.0, 10.0),
        "MSA": (0.001103, 0.001103, 0.001103, -0.002826, -0.002826, -0.002826),
        "FEA": (0.001105, 0.001105, 0.001105, -0.002796, -0.002796, -0.002796),
    },
}


#: Gonçalves et al. (2016) §3.2.3: the three weights hung at the platform centre (node 4) of
#: the prototype for Table VI [kg] (P1, P2, P3), with g = 9.81 m/s².
TABLE_VI_LOADS = (0.9935, 1.2435, 1.4915)

#: Gonçalves et al. (2016) Table VI, as transcribed in the seed: dial-indicator displacements of
#: the platform points 3, 5, 11 and 17 in ``z_b`` (the column header says δy) under P1, P2, P3
#: [mm]: the paper's MSA value, the measured mean, its standard deviation, and the printed
#: error [%]. Fig. 8(b)'s node numbering and the test bed's load direction are not in the
#: transcript.
TABLE_VI: dict[int, dict[str, tuple]] = {
    17: {"MSA": (2.136, 2.673, 3.206), "measured": (1.995, 2.696, 3.201),
         "std": (0.047, 0.047, 0.049), "error_percent": (6.6, 0.9, 0.16)},
    11: {"MSA": (2.250, 2.817, 3.378), "measured": (2.058, 2.736, 3.460),
         "std": (0.030, 0.028, 0.004), "error_percent": (8.5, 2.9, 2.4)},
    5: {"MSA": (2.062, 2.581, 3.096), "measured": (1.897, 2.540, 3.260),
        "std": (0.015, 0.010, 0.012), "error_percent": (8.0, 1.7, 5.3)},
    3: {"MSA": (2.062, 2.581, 3.438), "measured": (2.013, 2.731, 3.663),
        "std": (0.004, 0.009, 0.030), "error_percent": (2.4, 5.8, 6.5)},
}


@dataclass(frozen=True)
class RSS6:
    """Parameters of the 6-RSS robot (SI). Defaults: the paper's values plus the assumptions
    of the module docstring.

    Attributes
    ----------
    arm, forearm : float
        Arm (R to S) and forearm (S to S) length [m]; paper: 0.3 m both.
    pair_spacing : float
        ``|b1b2| = |p1p2|`` [m]; paper: 0.076 m.
    base_offset : float
        Distance ``c`` of a pair's midpoint from the base origin along its axis [m]
        (assumption 4 of the module docstring: ``c = L`` puts each forearm normal to its arm).
    diameter : float
        Solid circular rod diameter [m]; paper: 0.005 m.
    E, G : float
        Young's and shear modulus [Pa]; paper: 2e11 Pa, 0.8e11 Pa.
    density : float
        Steel density [kg/m³] (URDF masses only; not in the paper).
    free_stiffness : float
        Spring [N·m/rad] of the passive revolutes that stand in for free joints (the U joints
        and leg 1's S joint); 0 makes them exactly free where the spec accepts it.
    """

    arm: float = 0.3
    forearm: float = 0.3
    pair_spacing: float = 0.076
    base_offset: float = 0.3
    diameter: float = 0.005
    E: float = 2.0e11
    G: float = 0.8e11
    density: float = 7850.0
    free_stiffness: float = 0.0

    def __post_init__(self) -> None:
        units = dict(arm="m", forearm="m", pair_spacing="m", base_offset="m", diameter="m",
                     E="Pa", G="Pa", density="kg/m³")
        for key, unit in units.items():
            positive_number(f"RSS6.{key}", getattr(self, key), unit)
        positive_number("RSS6.free_stiffness", self.free_stiffness, "N·m/rad", allow_zero=True)
        if self.base_offset <= self.pair_spacing / 2:
            raise InputError(
                f"RSS6.base_offset {self.base_offset!r} m must exceed half the pair spacing "
                f"({self.pair_spacing / 2!r} m) so both R joints of a pair sit on the positive "
                "half-axis"
            )
        disc = _closure_discriminant(self)
        if disc < 0:
            raise InputError(
                f"RSS6: the legs cannot close at α = 0 (discriminant {disc:.4g} m² < 0); "
                "lengthen the forearm or move base_offset"
            )

    @property
    def area(self) -> float:
        """Rod cross-section ``π d²/4`` [m²]."""
        return math.pi * self.diameter**2 / 4.0

    @property
    def inertia(self) -> float:
        """Rod second moment of area ``π d⁴/64`` [m⁴] (about either transverse axis)."""
        return math.pi * self.diameter**4 / 64.0


def _closure_discriminant(p: RSS6) -> float:
    b = p.base_offset + p.arm
    return b * b - 3.0 * (p.base_offset**2 + p.arm**2 - p.forearm**2)


def platform_height(p: RSS6 = RSS6()) -> float:
    """``h`` of the platform centre ``H = (h, h, h)`` [m] from the loop closure at α = 0.

    ``|H − c e_k − L_arm e_{k+1}| = L_forearm`` (the same equation for all six legs) gives
    ``3h² − 2(c + L_arm) h + c² + L_arm² − L_forearm² = 0``; the larger root is returned.
    """
    return (p.base_offset + p.arm + math.sqrt(_closure_discriminant(p))) / 3.0


def symmetry_rotation() -> np.ndarray:
    """``R₃``: rotation by +120° about ``(1, 1, 1)/√3``, the cyclic permutation
    ``e_x → e_y → e_z → e_x`` (3×3, det +1). It maps leg ``i`` onto leg ``i + 2`` (mod 6)."""
    return np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True, eq=False)
class Geometry:
    """Points and directions of the robot at α = 0, base frame [m] (rows: legs 1..6).

    Attributes
    ----------
    base : (6, 3) array
        R joint centres ``b_i``.
    r_axis : (6, 3) array
        R joint axes (unit).
    arm_tip : (6, 3) array
        Arm–forearm S joint centres ``a_i``.
    platform_point : (6, 3) array
        Forearm–platform S joint centres ``p_i``.
    centre : (3,) array
        Platform centre ``H`` (node 4 of the paper, where the load acts).
    forearm_dir : (6, 3) array
        Unit forearm vectors ``n_i = (p_i − a_i)/|p_i − a_i|``.
    u_axes : (6, 2, 3) array
        The universal joint's two axes at ``a_i``: ``e_k`` and ``e_{k+1}`` (base axes, so that
        URDF joint axes stay aligned). The direction it locks, ``e_k × e_{k+1} = e_{k+2}``, is
        not normal to the forearm (``n · e_{k+2} = h / L_forearm > 0``), so it blocks the spin.
    """

    base: np.ndarray
    r_axis: np.ndarray
    arm_tip: np.ndarray
    platform_point: np.ndarray
    centre: np.ndarray
    forearm_dir: np.ndarray
    u_axes: np.ndarray


def geometry(p: RSS6 = RSS6()) -> Geometry:
    """The robot at α1..α6 = 0 (module docstring, assumptions 1–4)."""
    E3 = np.eye(3)
    s = p.pair_spacing / 2.0
    h = platform_height(p)
    H = np.full(3, h)
    base, axis, tip, plat, u = [], [], [], [], []
    for k in range(3):
        ek, enext = E3[k], E3[(k + 1) % 3]
        for sigma in (-s, s):
            b = (p.base_offset + sigma) * ek
            a = b + p.arm * enext
            pp = H + sigma * ek
            base.append(b)
            axis.append(ek)
            tip.append(a)
            plat.append(pp)
            u.append((ek, enext))
    tip_a, plat_a = np.array(tip), np.array(plat)
    d = plat_a - tip_a
    n = d / np.linalg.norm(d, axis=1)[:, None]
    out = Geometry(np.array(base), np.array(axis), tip_a, plat_a, H, n, np.array(u))
    for name in ("base", "r_axis", "arm_tip", "platform_point", "centre", "forearm_dir",
                 "u_axes"):
        getattr(out, name).setflags(write=False)
    return out


def closed_form_compliance(p: RSS6 = RSS6()) -> np.ndarray:
    r"""6×6 compliance at the platform centre from two-force-member statics (no MSA).

    ``K = Σ k_i ŝ_i ŝ_iᵀ`` with ``ŝ_i = [n_i; (p_i − H) × n_i]`` and
    ``k_i = 1/(n_iᵀ C_a n_i + L_f/EA)``, ``C_a = (L_a³/3EI)(I − t tᵀ) + (L_a/EA) t tᵀ`` the
    cantilever arm's tip compliance (``t`` the arm direction, Euler–Bernoulli). Returns
    ``C = K⁻¹`` [m/N, m/(N·m); rad/N, rad/(N·m)], base axes, ``[linear; angular]``.
    """
    g = geometry(p)
    EA, EI = p.E * p.area, p.E * p.inertia
    K = np.zeros((6, 6))
    for i in range(6):
        t = (g.arm_tip[i] - g.base[i]) / p.arm
        Ca = p.arm**3 / (3 * EI) * (np.eye(3) - np.outer(t, t)) + p.arm / EA * np.outer(t, t)
        n = g.forearm_dir[i]
        k = 1.0 / (n @ Ca @ n + p.forearm / EA)
        s = np.concatenate([n, np.cross(g.platform_point[i] - g.centre, n)])
        K += k * np.outer(s, s)
    return np.linalg.inv(K)


def structure(p: RSS6 = RSS6(), *, s_joints: str = "spherical", platform: str = "rigid"):
    """The 6-RSS as a :class:`stiffkit.msa.Structure` built directly (no URDF, no spec).

    Each leg: clamped R node ``b`` — arm beam — S joint at ``a`` — forearm beam — S joint at
    ``p`` — platform. One S joint of each leg is a universal joint (spin about the forearm
    blocked, see the module docstring) so that the structure is not a mechanism.

    Parameters
    ----------
    p : RSS6
    s_joints : {"spherical", "weld"}
        ``spherical``: the paper's stated mechanics (eq. 57, ``k_a = 0``: free rotations,
        exactly, as in the bundled model); ``weld``: every S joint rigid (a welded frame).
    platform : {"rigid", "rods"}
        ``rigid``: the platform is a rigid body; ``rods``: the platform is the paper's three
        crossed segments, six beams of the same 5 mm rod from the centre to each S point.
        ``s_joints="weld", platform="rods"`` is the paper's 19-node, 18-element frame, which
        reproduces Table V (module docstring).

    Returns
    -------
    (Structure, int)
        The structure and the index of the platform-centre node.
    """
    from .. import msa

    if s_joints not in ("spherical", "weld"):
        raise InputError(f"s_joints must be 'spherical' or 'weld', got {s_joints!r}")
    if platform not in ("rigid", "rods"):
        raise InputError(f"platform must be 'rigid' or 'rods', got {platform!r}")
    g = geometry(p)
    nodes = [g.centre]
    elements, joints, supports, rigid = [], [], [], []

    def node(x) -> int:
        nodes.append(np.asarray(x, dtype=float))
        return len(nodes) - 1

    for i in range(6):
        b = node(g.base[i])
        supports.append(msa.Support(b))
        arm_end, fore_start = node(g.arm_tip[i]), node(g.arm_tip[i])
        fore_end, plat = node(g.platform_point[i]), node(g.platform_point[i])
        elements += [(b, arm_end), (fore_start, fore_end)]
        if platform == "rigid":
            rigid.append((0, plat))
        else:
            elements.append((0, plat))
        if s_joints == "weld":
            joints += [msa.Joint(arm_end, fore_start, "weld"), msa.Joint(fore_end, plat, "weld")]
        else:
            joints.append(_universal(arm_end, fore_start, g.forearm_dir[i]))
            joints.append(msa.Joint(fore_end, plat, "spherical"))
    n = len(elements)
    I, A = np.full(n, p.inertia), np.full(n, p.area)
    elems = msa.FrameElements(np.array(elements, dtype=int), E=np.full(n, p.E),
                              G=np.full(n, p.G), A=A, Iy=I, Iz=I, J=2 * I)
    st = msa.Structure(np.array(nodes), elems, joints=tuple(joints), supports=tuple(supports),
                       rigid_links=tuple(rigid))
    return st, 0


def _universal(a: int, b: int, n: np.ndarray):
    """A universal joint as an msa joint: free about the two directions normal to the forearm
    ``n``, rigid in translation and about ``n`` (the spin). Built from the ``spherical`` kind
    with its local-z spring locked (``inf``); local z is ``n``."""
    from .. import msa

    frame = msa.frame_from_axis(n)
    return msa.Joint(a, b, "spherical", frame=frame, spring=np.array([0.0, 0.0, np.inf]))


# --------------------------------------------------------------------------- files


def _num(x: float) -> str:
    """Text of a float: 12 significant digits when that is exact to 1e-15, else the shortest
    round-trip form (no ``-0``)."""
    x = float(x)
    if x == 0.0:
        return "0"
    if not 1e-4 <= abs(x) < 1e5:
        mantissa, exponent = f"{x:.12e}".split("e")
        short = f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    else:
        short = f"{x:.12g}"
    return short if abs(float(short) - x) <= 1e-15 * abs(x) else repr(x)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _rod_inertial(p: RSS6, direction: np.ndarray, length: float) -> str:
    """URDF inertial of a solid rod from the link origin along ``direction`` [m]."""
    r = p.diameter / 2
    m = p.density * p.area * length
    axial, transverse = m * r * r / 2, m * (3 * r * r + length**2) / 12
    t = direction / np.linalg.norm(direction)
    Ic = transverse * (np.eye(3) - np.outer(t, t)) + axial * np.outer(t, t)
    c = 0.5 * length * t
    return (f'    <inertial><origin xyz="{_vec(c)}"/><mass value="{m:.6g}"/>\n'
            f'      <inertia ixx="{Ic[0, 0]:.6g}" iyy="{Ic[1, 1]:.6g}" izz="{Ic[2, 2]:.6g}" '
            f'ixy="{Ic[0, 1]:.6g}" ixz="{Ic[0, 2]:.6g}" iyz="{Ic[1, 2]:.6g}"/></inertial>\n')


_LIMIT = '<limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="3"/>'


def _revolute(name, parent, child, xyz, axis) -> str:
    return (f'  <joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/>\n'
            f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/><axis xyz="{_vec(axis)}"/>\n'
            f'    {_LIMIT}</joint>\n')


def _fixed(name, parent, child, xyz) -> str:
    return (f'  <joint name="{name}" type="fixed"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{_vec(xyz)}" rpy="0 0 0"/></joint>\n'
            f'  <link name="{child}"/>\n')


def urdf(p: RSS6 = RSS6()) -> str:
    """The URDF of ``urdf/rss6.urdf`` (module docstring): a tree, closed by the spec.

    Every joint frame is parallel to the base frame (``rpy = 0``), so joint axes and offsets
    are written in base coordinates; ``q = 0`` is α1..α6 = 0 with all loops closed.
    """
    g = geometry(p)
    h = platform_height(p)
    out = [f"""<?xml version="1.0"?>
<!-- rss6: the 6-RSS parallel robot of Goncalves, Carbone, Carvalho & Ceccarelli (2016), 3.2,
     at alpha1..alpha6 = 0 (q = 0). Written by stiffkit.examples.rss6.urdf(); do not edit by
     hand (tests/test_rss6.py checks this file equals the generator's output).

     From the paper: arms {_num(p.arm)} m, forearms {_num(p.forearm)} m, solid steel rods
     d = {_num(p.diameter)} m (E = {_num(p.E)} Pa, G = {_num(p.G)} Pa: rss6.stiffness.toml);
     |b1b2| = |p1p2| = {_num(p.pair_spacing)} m; R joints blocked; S joints free in rotation
     (eq. 57, k_a = 0); load at the platform centre (frame platform_centre, node 4).
     Assumed (the paper gives no dimensions for these; see stiffkit/examples/rss6.py):
       - cube-corner base: pair k (legs 2k+1, 2k+2) on base axis e_k = x, y, z, turning
         about it, at b = (c -/+ s) e_k, s = {_num(p.pair_spacing / 2)} m;
       - arms at alpha = 0 along the next axis e_(k+1) (x -> y -> z -> x);
       - platform axes parallel to the base axes; its three crossed segments (pair k's along
         e_k) meet at the centre H = (h, h, h); S points p = H -/+ s e_k (parallelogram pairs);
       - home pose: each forearm normal to its arm and its R axis, which gives
         c = {_num(p.base_offset)} m; h = {_num(h)} m from the loop closure |p - a| = forearm.
     Symmetry: the 120 deg rotation about (1, 1, 1) maps leg i onto leg i+2 (chiral robot).
     Modelling: URDF is a tree and stiffkit joints are never free, so each forearm hangs off
     its arm by a universal joint (leg<i>_u1, leg<i>_u2; it blocks the forearm's spin, which
     carries no load) and the platform off leg 1's forearm by a spherical joint of three
     revolutes (leg1_s1..3). These passive revolutes are free (spring
     {_num(p.free_stiffness)} N m/rad). Legs 2-6 close on the
     platform by spherical closures (spec): compute with method "msa" (the Jacobian methods
     see the tree only). Masses: arms and forearms are rho = {_num(p.density)} kg/m3 rods;
     the platform has no mass (not given). -->
<robot name="rss6">
  <link name="base_link"/>
"""]
    for i in range(6):
        leg = f"leg{i + 1}"
        arm_vec = g.arm_tip[i] - g.base[i]
        fore_vec = g.platform_point[i] - g.arm_tip[i]
        out.append(_revolute(f"{leg}_r", "base_link", f"{leg}_arm", g.base[i], g.r_axis[i]))
        out.append(f'  <link name="{leg}_arm">\n{_rod_inertial(p, arm_vec, p.arm)}  </link>\n')
        out.append(_revolute(f"{leg}_u1", f"{leg}_arm", f"{leg}_cross", arm_vec,
                             g.u_axes[i, 0]))
        out.append(f'  <link name="{leg}_cross"/>\n')
        out.append(_revolute(f"{leg}_u2", f"{leg}_cross", f"{leg}_forearm", np.zeros(3),
                             g.u_axes[i, 1]))
        out.append(f'  <link name="{leg}_forearm">\n{_rod_inertial(p, fore_vec, p.forearm)}'
                   '  </link>\n')
        out.append(_fixed(f"{leg}_forearm_end_joint", f"{leg}_forearm", f"{leg}_forearm_end",
                          fore_vec))
    # the platform hangs off leg 1's forearm end by a spherical joint (three revolutes)
    E3 = np.eye(3)
    fore1 = g.platform_point[0] - g.arm_tip[0]
    out.append(_revolute("leg1_s1", "leg1_forearm", "leg1_s_link1", fore1, E3[0]))
    out.append('  <link name="leg1_s_link1"/>\n')
    out.append(_revolute("leg1_s2", "leg1_s_link1", "leg1_s_link2", np.zeros(3), E3[1]))
    out.append('  <link name="leg1_s_link2"/>\n')
    out.append(_revolute("leg1_s3", "leg1_s_link2", "platform", np.zeros(3), E3[2]))
    out.append('  <link name="platform"/>\n')
    p1 = g.platform_point[0]
    out.append(_fixed("platform_centre_joint", "platform", "platform_centre", g.centre - p1))
    for i in range(6):
        out.append(_fixed(f"platform_p{i + 1}_joint", "platform", f"platform_p{i + 1}",
                          g.platform_point[i] - p1))
    out.append("</robot>\n")
    return "".join(out)


def spec_toml(p: RSS6 = RSS6()) -> str:
    """The stiffness spec of ``urdf/rss6.stiffness.toml`` (module docstring)."""
    g = geometry(p)
    free = '"free"' if p.free_stiffness == 0 else _num(p.free_stiffness)
    d, E, G = _num(p.diameter), _num(p.E), _num(p.G)
    out = [f"""# Stiffness spec of the bundled 6-RSS (urdf/rss6.urdf), Goncalves et al. (2016) 3.2.
# Written by stiffkit.examples.rss6.spec_toml(); do not edit by hand. SI units.
# Arms and forearms: solid steel rods d = {d} m, E = {E} Pa, G = {G} Pa
# (the paper's values; the density only gives masses). R joints blocked (inf). The U
# joints (legs 1-6) and leg 1's S joint are passive: stiffness {free} (N·m/rad).
# Legs 2-6 close on the platform
# by spherical closures: free in rotation, rigid in translation (eq. 57's k_l = 2e11 N/m is
# rigid next to the rods). Closed loops: use method "msa"; the tree-only methods (joints,
# vjm) refuse free joints.

[materials.steel_goncalves_rss]
E = {_num(p.E)}           # Pa
G = {_num(p.G)}           # Pa
density = {_num(p.density)}    # kg/m³

[tip]
frame = "platform_centre"   # the paper's node 4, where the load acts
"""]
    section = f'{{ shape = "circle", diameter = {_num(p.diameter)} }}'
    for i in range(6):
        leg = f"leg{i + 1}"
        arm_vec = g.arm_tip[i] - g.base[i]
        fore_vec = g.platform_point[i] - g.arm_tip[i]
        out.append(f"""
[joints.{leg}_r]
stiffness = inf             # blocked actuator (boundary condition of the paper)

[joints.{leg}_u1]
stiffness = {free}           # passive joint

[joints.{leg}_u2]
stiffness = {free}           # passive joint

[links.{leg}_arm]
material = "steel_goncalves_rss"
section = {section}   # m
points = [[0, 0, 0], [{", ".join(_num(x) for x in arm_vec)}]]   # R to S, link frame [m]

[links.{leg}_forearm]
material = "steel_goncalves_rss"
section = {section}   # m
points = [[0, 0, 0], [{", ".join(_num(x) for x in fore_vec)}]]   # S to S [m]
""")
    for j in (1, 2, 3):
        out.append(f"""
[joints.leg1_s{j}]
stiffness = {free}           # leg 1's platform S joint (passive)
""")
    for i in range(1, 6):
        out.append(f"""
[[closures]]
frame_a = "leg{i + 1}_forearm_end"
frame_b = "platform_p{i + 1}"
type = "spherical"          # the forearm-platform S joint of leg {i + 1}
""")
    return "".join(out)
