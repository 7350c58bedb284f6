CELLS = [
("md", r"""
# Validation against Gonçalves, Carbone, Carvalho & Ceccarelli (2016)

The planar 2R case study of §3.1: two links of $L = 0.3$ m, solid steel rods of $d = 5$ mm
($E = 2\times10^{11}$ Pa), joint springs $k = 1000$ N·m/rad, $\theta = (90°, -90°)$ and a unit
force $F_x = 1$ N at the tip B. stiffkit's bundled model `planar_2r` carries exactly this.

The paper compares five methods: Tsai's Jacobian, Komatsu/Yoon's segment formulation, the
Component Matrix Formulation $K = (DBA)^{-1}$, MSA and FEA, on Tables II (joints only), III
(links only) and IV (both), and MSA/FEA on the 6-RSS of Table V. Below: stiffkit's numbers
beside the paper's and the exact closed forms, Komatsu/Yoon's equations as printed, what the
FEA column says, and at the end one table of all five methods with their times. Units: mm and
rad. Every number in the text is computed and asserted in a code cell next to it.
"""),
("code", r"""
import math
import timeit
import numpy as np
import stiffkit
from stiffkit.methods.components import component_loads

robot = stiffkit.load_robot("planar_2r")
q = np.radians([90.0, -90.0])
w = [1.0, 0, 0, 0, 0, 0]                      # N, at the tip, world axes
L, d, E, k = 0.3, 0.005, 2.0e11, 1000.0
I, A = math.pi * d**4 / 64, math.pi * d**2 / 4
EI = E * I

spec = robot.spec
links_only = robot.with_spec(stiffkit.StiffnessSpec(
    {n: stiffkit.JointSpec(n, "inf") for n in spec.joints}, spec.links, spec.materials, spec.tip))
joints_only = robot.with_spec(stiffkit.StiffnessSpec(spec.joints, {}, spec.materials, spec.tip))
CASES = {"II": joints_only, "III": links_only, "IV": robot}   # the robot each table describes

def dx(r, method, **kw):
    return stiffkit.deflection(r, q, w, method=method, **kw).displacement

# closed forms (see tests/test_vjm.py)
phi_link = -L**2 / (2 * E * I)
EXACT = {"II": np.array([0.09e-3, -0.09e-3, 0, 0, 0, -0.3 / k]),
         "III": np.array([L**3 / (3 * E * I) + L / (E * A), phi_link * L, 0, 0, 0, phi_link])}
EXACT["IV"] = EXACT["II"] + EXACT["III"]
for t, r in CASES.items():
    for m in ("joints", "vjm", "components", "msa"):
        if m == "joints" and t != "II":
            continue
        np.testing.assert_allclose(dx(r, m), EXACT[t], rtol=1e-9, atol=1e-15)
mm = lambda v: v * 1e3
for t, r in CASES.items():
    v = dx(r, "vjm")
    print(f"Table {t:>3}: exact (= stiffkit joints/vjm/components/msa)  δx = {mm(v[0]):.5f} mm,"
          f" δy = {mm(v[1]):.5f} mm, φz = {v[5]:.6f} rad")
"""),
("code", r"""
PAPER = {  # Gonçalves et al. (2016) Tables II-IV: (δx [mm], δy [mm], φz [rad]), time [s]
    "II": {"Komatsu/Yoon": ((0.09, -0.09, 0.0), 0.21), "Tsai": ((0.09, -0.09, 0.0), 0.01),
           "MSA": ((0.2518, -0.3249, -0.0011), 0.183)},
    "III": {"Komatsu/Yoon": ((1.4347, -2.1676, -0.0073), 3.095),
            "MSA": ((1.4668, -2.2001, -0.0073), 0.109), "FEA": ((1.483, -2.198, 0.0), 3.0)},
    "IV": {"Komatsu/Yoon": ((1.5234, -2.2567, -0.0073), 3.49),
           "MSA": ((1.5720, -2.3050, -0.0076), 0.1818)},
}
ex = {t: (mm(v[0]), mm(v[1]), v[5]) for t, v in EXACT.items()}
s = {
    "II_turn": f"{-0.3 / k:.0e}",
    "III_dx": f"{ex['III'][0]:.5f}", "III_dy": f"{ex['III'][1]:.5f}",
    "III_trunc": f"{math.trunc(ex['III'][1] * 1e4) / 1e4:.4f}",
    "III_round": f"{ex['III'][1]:.4f}",
    "IV": f"({ex['IV'][0]:.4f}, {ex['IV'][1]:.4f})", "IV_phi": f"{ex['IV'][2]:.5f}",
}
# Table IV's MSA column against Table II's Komatsu/Tsai column + Table III's MSA column ...
msa4 = np.array(PAPER["IV"]["MSA"][0][:2])
sum_tsai = np.array(PAPER["II"]["Tsai"][0][:2]) + np.array(PAPER["III"]["MSA"][0][:2])
# ... and against the paper's own MSA columns of Tables II + III
sum_msa = np.array(PAPER["II"]["MSA"][0][:2]) + np.array(PAPER["III"]["MSA"][0][:2])
s["over_tsai"] = [f"{100 * (a / b - 1):.2g}" for a, b in zip(msa4, sum_tsai)]
s["under_msa"] = [f"{100 * (1 - a / b):.2g}" for a, b in zip(msa4, sum_msa)]
s["sum_msa"] = f"({sum_msa[0]:.4f}, {sum_msa[1]:.4f})"
print(s)
assert s == {"II_turn": "-3e-04", "III_dx": "1.46685", "III_dy": "-2.20016",
             "III_trunc": "-2.2001", "III_round": "-2.2002", "IV": "(1.5568, -2.2902)",
             "IV_phi": "-0.00763", "over_tsai": ["0.98", "0.65"], "under_msa": ["8.5", "8.7"],
             "sum_msa": "(1.7186, -2.5250)"}
"""),
("md", r"""
## Where stiffkit and the paper differ, and why

* **Table II** — δx, δy agree exactly (0.09, −0.09 mm). The paper prints φz = 0 in all three
  columns, but the tip turns by δθ₁ + δθ₂ = −0.3 N·m / k = −3e-04 rad (the rotation row
  [1, 1] of its own eq. 52 gives it, below), and its Table IV MSA column (−0.0076 = −0.0073 − 0.0003)
  contains it. The paper's MSA column (0.2518, −0.3249 mm) models the joints with extra linear
  and angular stiffnesses it does not state ("no knowledge of values corresponding to k_lx,
  k_ly, ...").
* **Table III** — stiffkit's exact beam theory (δx = FL³/3EI + FL/EA = 1.46685 mm,
  φz = −FL²/2EI, δy = φz L = −2.20016 mm) matches the MSA column; the paper's −2.2001 is the
  exact value truncated (rounding gives −2.2002). The Komatsu/Yoon column is explained below,
  the FEA column after it.
* **Table IV** — joint springs and link beams are in series, so compliances add: the exact result
  is Table II + Table III = (1.5568, −2.2902) mm, φz = −0.00763 rad. The paper's MSA column
  (1.5720, −2.3050) is 0.98 % and 0.65 % larger than Table II's Komatsu/Tsai column plus
  Table III's MSA column; against its own MSA columns of Tables II and III, (1.7186, −2.5250)
  mm, it is 8.5 % and 8.7 % smaller. With the unstated joint stiffnesses of its Table II MSA
  model neither can be reproduced, so stiffkit tests the exact theory.
"""),
("md", r"""
## Komatsu/Yoon as printed (eqs. 34–53)

The paper's segment formulation for the 2R: the forces normal to the links (35), the cantilever
deflections δ₁, δ₂ and rotations φ₁, φ₂ (36), the end-effector pose $f_T = (x_B, y_B, θ_T)$
(34, 38–39) with $θ_{aux}$ (44), the link Jacobian $J_l = ∂f_T/∂(δ_1, δ_2)$ (42–44) with the
lumped link stiffnesses $k_1$, $k_{12} = 0$, $k_2$ (47–49), $C_l = J_l K_l^{-1} J_l^T$ (40), the
joint Jacobian (52) and $C_{art}$ (50), $C_T = C_l + C_{art}$ (53). $J_l$ and $J_{art}$ contain
δ₁, δ₂: the function below evaluates them either at the undeformed pose or, as the paper's
numbers show it did, at the pose deflected by (36) under the analysed load.
"""),
("code", r"""
def komatsu_yoon(F, th1, th2, *, L1, L2, EI1, EI2, ka=None, links=True, deflected=True, k2=None):
    # Gonçalves et al. (2016) eqs. (34)-(53) as printed; F = (Fx, Fy) [N] at B.
    # Returns C_T (3x3 on (x_B, y_B, θ_T) [m, rad] per (Fx, Fy, M) [N, N·m]), its parts and φ1.
    Fx, Fy = F
    F1, F2 = Fx * math.sin(th2) + Fy * math.cos(th2), Fy                      # (35)
    M1, M2 = L2 * Fy, 0.0
    d1 = L1**3 / (3 * EI1) * F1 + L1**2 / (2 * EI1) * M1                      # (36)
    d2 = L2**3 / (3 * EI2) * F2 + L2**2 / (2 * EI2) * M2
    phi1 = L1**2 / (2 * EI1) * F1 + L1 / EI1 * M1
    if not (links and deflected):
        d1 = d2 = 0.0
    ta = th1 + 3 * d1 / (2 * L1) + 3 * d2 * EI2 * L1 / (4 * L2**2 * EI1) + th2     # (44)
    s, c = math.sin(ta), math.cos(ta)
    Jl = np.array([                                                            # (42)-(44)
        [-math.sin(th1) - 3 * L2 * s / (2 * L1) - 3 * d2 * c / (2 * L1),
         -3 * EI2 * L1 * s / (4 * L2 * EI1) - s - 3 * d2 * EI2 * L1 * c / (4 * L2**2 * EI1)],
        [math.cos(th1) + 3 * L2 * c / (2 * L1) - 3 * d2 * s / (2 * L1),
         3 * EI2 * L1 * c / (4 * L2 * EI1) + c - 3 * d2 * EI2 * L1 * s / (4 * L2**2 * EI1)],
        [3 / (2 * L1), 3 * EI2 * L1 / (4 * L2**2 * EI1) + 3 / (2 * L2)]])
    k1 = 3 * EI1 / L1**3                                                        # (47), (48)
    if k2 is None:                                                              # (49)
        k2 = (9 * L1 * L2 * EI2**2 * (4 * L1 - 4 * L1 * math.cos(th2) + L2)
              + 12 * EI1 * EI2 * L2**3) / (4 * EI1 * L2**6)
    C_l = Jl @ np.diag([1 / k1, 1 / k2]) @ Jl.T if links else np.zeros((3, 3))    # (40)
    C_art = np.zeros((3, 3))
    if ka is not None:
        Ja = np.array([                                                        # (52)
            [-L1 * math.sin(th1) - d1 * math.cos(th1) - L2 * s - d2 * c, -L2 * s - d2 * c],
            [L1 * math.cos(th1) - d1 * math.sin(th1) + L2 * c - d2 * s, L2 * c - d2 * s],
            [1.0, 1.0]])
        C_art = Ja @ np.diag([1 / ka[0], 1 / ka[1]]) @ Ja.T                     # (50)
    return {"C_T": C_l + C_art, "C_l": C_l, "J_l": Jl, "k2": k2, "phi1": phi1}   # (53)

args = dict(L1=L, L2=L, EI1=EI, EI2=EI)
KY = {"II": dict(ka=(k, k), links=False), "III": dict(), "IV": dict(ka=(k, k))}
F3 = np.array([1.0, 0.0, 0.0])                                                  # (Fx, Fy, M)
ky = {t: komatsu_yoon((1.0, 0.0), *q, **args, **kw)["C_T"] @ F3 for t, kw in KY.items()}
for t, v in ky.items():
    print(f"Table {t:>3}, as printed: δx = {mm(v[0]):.4f} mm, δy = {mm(v[1]):.4f} mm, "
          f"φz (row 3 of C_T) = {v[2]:.5f} rad;  paper {PAPER[t]['Komatsu/Yoon'][0]}")
"""),
("code", r"""
# the digits it reproduces, and those it does not
got = {t: (round(mm(v[0]), 4), round(mm(v[1]), 4)) for t, v in ky.items()}
assert got["II"] == (0.09, -0.09)
assert got["III"][0] == 1.4347 and got["IV"][0] == 1.5234           # δx: the printed digits
assert got["III"][1] == -2.1690 and got["IV"][1] == -2.2581         # δy: 0.0014 mm off
# at the undeformed pose the printed link model is exact for this load
lin = komatsu_yoon((1.0, 0.0), *q, **args, deflected=False)
bending = np.array([L**3 / (3 * EI), -L**3 / (2 * EI), -L**2 / (2 * EI)])  # no FL/EA
np.testing.assert_allclose(lin["C_T"] @ F3, bending, rtol=1e-12)
res = komatsu_yoon((1.0, 0.0), *q, **args)
J11 = res["J_l"][0, 0]
rel = (ky["III"][:2] / EXACT["III"][:2] - 1) * 100
# what stiffkit's loaded mode (large rotations of the same beams, dead load) gives at 1 N
nl = stiffkit.deflection(links_only, q, w, method="vjm", loaded=True).displacement
rel_nl = (nl[:2] / EXACT["III"][:2] - 1) * 100
# k2 (49) matters only for a load across link 2: the Fy column, theirs and exact beam theory
Fy = np.array([0.0, 1.0, 0.0])
ky_fy = komatsu_yoon((0.0, 1.0), *q, **args, deflected=False)["C_T"] @ Fy
ex_fy = stiffkit.deflection(links_only, q, [0, 1.0, 0, 0, 0, 0], method="vjm").displacement
# the one k2 that reproduces their δy digits, truncated like the MSA column's -2.2001
k12 = 12 * EI / L**3
alt = {t: komatsu_yoon((1.0, 0.0), *q, **args, **kw, k2=k12)["C_T"] @ F3
       for t, kw in KY.items() if t != "II"}
trunc = {t: tuple(math.trunc(mm(v[i]) * 1e4) / 1e4 for i in (0, 1)) for t, v in alt.items()}
s = {"J11": f"{J11:.5f}", "rel": [f"{v:.2f}" for v in rel], "rel_nl": [f"{v:.2f}" for v in rel_nl],
     "phi_ct": [f"{ky[t][2]:.5f}" for t in ("III", "IV")], "phi1": f"{res['phi1']:.4f}",
     "k2": f"{res['k2'] * L**3 / EI:.2f}", "fy": (f"{mm(ky_fy[1]):.3f}", f"{mm(ex_fy[1]):.3f}"),
     "fy_rel": f"{100 * (ky_fy[1] / ex_fy[1] - 1):.0f}", "trunc": trunc,
     "lin": f"{mm(bending[0]):.5f}", "axial": f"{mm(L / (E * A)):.1e}",
     "turn": f"{1e3 * 3 * -L**3 / (3 * EI) / (2 * L):.1f}", "II_phi": f"{ky['II'][2]:.0e}",
     "off": [f"{PAPER[t]['Komatsu/Yoon'][0][1] - mm(ky[t][1]):.4f}" for t in ("III", "IV")]}
print(s)
assert s == {"J11": "-0.98900", "rel": ["-2.19", "-1.42"], "rel_nl": ["-1.61", "-1.92"],
             "phi_ct": ["-0.00722", "-0.00752"], "phi1": "-0.0073", "k2": "14.25",
             "fy": ("4.246", "5.867"), "fy_rel": "-28",
             "trunc": {"III": (1.4347, -2.1676), "IV": (1.5234, -2.2567)},
             "lin": "1.46677", "axial": "7.6e-05", "turn": "-7.3", "II_phi": "-3e-04",
             "off": ["0.0014", "0.0014"]}
"""),
("md", r"""
What the printed formulation gives, and which of its terms differs from exact beam theory:

* **The pose it is evaluated at.** At the undeformed pose the printed $J_l$ and $k_1$ are exact
  for this load: they give δx = FL³/3EI = 1.46677 mm and δy = −2.20016 mm to round-off, beam
  theory without link 2's axial stretch FL/EA (7.6e-05 mm), which their model leaves out. The
  paper's numbers come from evaluating $J_l$ and $J_{art}$ at the pose deflected by (36) under the very load
  analysed (δ₁ = −FL³/3EI): $θ_{aux}$ (44) then holds $3δ_1/2L_1 = -7.3$ mrad, which turns
  $J_{l,11}$ from −1 into −0.98900. That reproduces the printed δx of Tables III and IV,
  1.4347 and 1.5234 mm, and makes the result load-dependent: −2.19 % in δx and −1.42 % in δy
  from the linear values. It is not the large-deflection answer either: the equilibrium of the
  same beams under a 1 N dead load (stiffkit's loaded mode) is −1.61 % and −1.92 % from linear.
* **φz.** Row 3 of their $C_T F$ gives −0.00722 and −0.00752 rad; the printed −0.0073 in both
  Tables III and IV is φ₁ of (36), −FL²/2EI = −0.0073 rad, without the joints' rotation.
* **k₂ (49)** evaluates to 14.25 EI/L³ here. It does not enter δ for $F_x$ at the undeformed
  pose; for a force across link 2 ($F_y$) the printed link model gives δy = 4.246 mm/N against
  5.867 mm/N from beam theory (−28 %). The model gives each link one deflection coordinate and
  ties its rotation to it by (37), φ₁ = 3δ₁/2L₁ — the relation of a force at the link's end, not
  of the moment $M_1 = L_2 F_y$ that a force across link 2 puts on link 1.
* **Table II.** With rigid links it is $C_{art}$ alone: 0.09 / −0.09 mm, and its rotation row
  [1, 1] gives φz = −3e-04 rad where the paper prints 0.
* **The δy digits.** As printed, δy comes out 0.0014 mm off the paper in both tables (−2.1690
  and −2.2581 mm against −2.1676 and −2.2567). Every printed digit of both tables — δx and δy,
  truncated like the MSA column's −2.2001 — follows if $k_2 = 12\,EI/L^3$, which is what (49)
  gives without its "+ L₂" term. The paper does not print its value of $k_2$, so this is the one
  reading that reproduces the table, not a confirmed misprint.
"""),
("md", r"""
## The FEA column, and FEA-style meshing in msa

The 2R's FEA (§3.1.4) is a SolidWorks model of the links "as solid body", default mesh, a unit
force along x; the 6-RSS's (§3.2.3) is an Ansys beam model, "divided in 10 parts". stiffkit's
`msa` can mesh every beam span into N elements (`mesh=N`, `--mesh N`, or `mesh` per link in
the spec; the result says N in `details["mesh"]`).
"""),
("code", r"""
fea = PAPER["III"]["FEA"][0]
meshed = {n: dx(links_only, "msa", mesh=n) for n in (1, 2, 10)}
for n, v in meshed.items():
    print(f"msa, {n:2d} element(s) per link: δx = {mm(v[0]):.5f} mm, δy = {mm(v[1]):.5f} mm,"
          f" φz = {v[5]:.6f} rad")
    np.testing.assert_allclose(v, EXACT["III"], rtol=1e-9, atol=1e-15)
shear_links = {n: stiffkit.LinkSpec(n, ls.material, section=ls.section, shear=True)
               for n, ls in spec.links.items()}
shear = dx(links_only.with_spec(stiffkit.StiffnessSpec(links_only.spec.joints, shear_links,
                                                       spec.materials, spec.tip)), "vjm")
s = {"fea_rel": [f"{100 * (fea[i] / ex['III'][i] - 1):+.2f}" for i in (0, 1)],
     "shear": f"{100 * (shear[0] / EXACT['III'][0] - 1):.3f}",
     "fea_turn": f"{fea[1] * 1e-3 / L:.2e}"}
print(s)
assert s == {"fea_rel": ["+1.10", "-0.10"], "shear": "0.015", "fea_turn": "-7.33e-03"}
"""),
("md", r"""
* **φz = 0.** A model of solid elements has translational degrees of freedom only, so a
  SolidWorks solid model has no nodal rotation to report: the 0 is "not computed", not a
  rotation. Its own δy says the tip turns: −2.198 mm over L₂ = 0.3 m is −7.33e-03 rad, as in
  the other columns.
* **δx +1.10 %, δy −0.10 % from beam theory.** Not discretisation: an Euler–Bernoulli beam mesh
  gives the exact values at 1, 2 or 10 elements per link (end loads: the element is exact). Not
  shear: Timoshenko shear adds 0.015 % to δx for these slender rods. What remains is the solid
  model itself — the geometry where the links meet and where they are clamped, where and how the
  unit force is applied, a default tetrahedral mesh — which the paper does not give, so the
  column cannot be reproduced; stiffkit tests the beam theory the other columns share.

Meshing matters under distributed loads, but not at the nodes: `msa` turns a line load into
consistent nodal loads (wL/2, ±wL²/12), and with them an Euler–Bernoulli element is exact at its
nodes for a uniform load too. What converges is the field between the nodes — the element's cubic
interpolation of a deflection that is really quartic. One 5 mm rod of 0.3 m clamped horizontally
under its own weight:
"""),
("code", r"""
from stiffkit import msa
rho, g0 = 7850.0, 9.81
wq = -rho * A * g0                                       # N/m, own weight along -y
rod = msa.Structure([[0, 0, 0], [L, 0, 0]], msa.FrameElements(
    [[0, 1]], E=E, G=7.7e10, A=A, Iy=I, Iz=I, J=2 * I, reference=[0, 1, 0]),
    supports=[msa.Support(0)])
tip_exact = wq * L**4 / (8 * EI)                          # wL⁴/8EI
xi = np.linspace(0, 1, 41)
print(" N   tip δ [µm]  exact [µm]   largest miss between nodes [µm]   wh⁴/384EI [µm]"
      "   lumped-load FEA tip [µm]")
conv = {}
for n in (1, 2, 4, 8, 16):
    st, emap = msa.subdivide(rod, n)
    u = msa.Analysis(st).solve(msa.LoadCase(uniform=(msa.UniformLoad(emap[0], [0, wq, 0]),))
                               ).displacements
    h = L / n
    miss = 0.0
    for j, e in enumerate(emap[0]):
        x = (j + xi) * h
        exact = wq * x**2 * (6 * L**2 - 4 * L * x + x**2) / (24 * EI)
        miss = max(miss, np.abs(exact - msa.element_shape(st, u, int(e), xi)[:, 1]).max())
    # an FEA that lumps the load to nodal forces (wh inside, wh/2 at the tip, no moments)
    xs = st.nodes[:, 0]
    lumped = [msa.NodalLoad(i, [0, wq * h * (0.5 if np.isclose(xs[i], L) else 1.0), 0, 0, 0, 0])
              for i in range(st.n_nodes) if xs[i] > 0]
    u_l = msa.Analysis(st).solve(msa.LoadCase(tuple(lumped))).displacements
    conv[n] = (u[1, 1], miss, abs(wq) * h**4 / (384 * EI), u_l[1, 1])
    print(f"{n:2d} {1e6 * u[1, 1]:11.4f} {1e6 * tip_exact:11.4f} {1e6 * miss:22.5f}"
          f" {1e6 * conv[n][2]:26.5f} {1e6 * u_l[1, 1]:20.4f}")
    np.testing.assert_allclose(u[1, 1], tip_exact, rtol=1e-10)
    np.testing.assert_allclose(miss, conv[n][2], rtol=1e-6, atol=1e-11 * abs(tip_exact))
s = {"n1": f"{100 * conv[1][1] / abs(tip_exact):.1f}", "n16": f"{conv[16][1] / abs(tip_exact):.0e}",
     "lump": [f"{100 * (conv[n][3] / tip_exact - 1):.2f}" for n in (1, 16)]}
print(s)
assert s == {"n1": "2.1", "n16": "3e-07", "lump": ["33.33", "0.13"]}
"""),
("md", r"""
The tip is wL⁴/8EI at every mesh; the largest miss between nodes is exactly wh⁴/384EI, 2.1 % of
the tip deflection with one element and 3e-07 of it with 16 ($1/48N^4$). An FEA that lumps the
load into nodal forces converges at the nodes too, from 33.33 % too soft at N = 1 to 0.13 % at
N = 16 ($1/3N^2$). Tests: `tests/test_msa_mesh.py`.

### Table V (6-RSS): MSA and the 10-element beam FEA

`stiffkit.examples.rss6.structure(s_joints="weld", platform="rods")` is the paper's own 19-node,
18-element frame, which reproduces Table V's MSA column to every printed digit
(`notebooks/validation_rss6.ipynb`). Meshed like the paper's Ansys model:
"""),
("code", r"""
from stiffkit.examples import rss6
frame6, centre = rss6.structure(s_joints="weld", platform="rods")
C6 = {n: msa.Analysis(msa.subdivide(frame6, n)[0]).node_compliance(centre) for n in (1, 10)}
np.testing.assert_allclose(C6[10], C6[1], rtol=1e-9, atol=1e-9 * np.abs(C6[1]).max())
T5 = {}
for case, row in rss6.TABLE_V.items():
    d6 = C6[1] @ np.r_[row["force"], np.zeros(3)]
    np.testing.assert_allclose(d6, row["MSA"], rtol=0, atol=5e-7)
    T5[case] = (d6, C6[10] @ np.r_[row["force"], np.zeros(3)], row)
fea_rel = max(np.abs(np.array(r["FEA"]) / np.array(r["MSA"]) - 1).max() for r in rss6.TABLE_V.values())
points = len(np.unique(np.round(np.asarray(frame6.nodes), 12), axis=0))  # welded pairs: one
s = {"fea": f"{100 * fea_rel:.1f}", "nodes": points, "elements": frame6.n_elements}
print(f"the frame: {s['nodes']} node points ({frame6.n_nodes} nodes, welded pairs sharing a"
      f" point), {s['elements']} elements; msa with 1 and with 10 elements"
      " per beam agree to 1e-9; the MSA column to 5e-7 m/rad;"
      f" the paper's FEA column differs from its MSA column by up to {s['fea']} %")
assert s == {"fea": "1.5", "nodes": 19, "elements": 18}
"""),
("md", r"""
Ten Euler–Bernoulli elements per beam change nothing under the platform's nodal loads, so the
paper's FEA column (up to 1.5 % from its MSA column) reflects Ansys' beam element formulation
or settings, not the mesh.

## All five methods side by side

Per table: the paper's number, stiffkit's, the exact value, and the time per configuration
(stiffkit: the compliance at one configuration, `cartesian_stiffness`, best of 3 × 10 calls
on this machine; the paper: its reported computational time). Komatsu/Yoon in stiffkit is the
function above (as printed, deflected pose); the Component Matrix Formulation has no column in
the paper's tables (it is in its §2.1.3); stiffkit's FEA-style column is `msa` with 10 elements
per beam. Table V (6-RSS, F = (10, 0, 0) N): δx, δy in mm, φz in rad; its "exact" is the
Euler–Bernoulli frame, which `msa` solves exactly at any mesh.
"""),
("code", r"""
def per_call(fn, number=10):
    return min(timeit.repeat(fn, number=number, repeat=3)) / number

METHODS = {  # the five methods: (paper's column, stiffkit's deflection and compliance calls)
    "Tsai": ("Tsai", "joints", {}),
    "Komatsu/Yoon": ("Komatsu/Yoon", None, {}),
    "Component matrices": (None, "components", {}),
    "MSA": ("MSA", "msa", {}),
    "FEA (10 elements/beam)": ("FEA", "msa", {"mesh": 10}),
}
rows, times = [], {}
for t, r in CASES.items():
    for label, (col, method, kw) in METHODS.items():
        if method == "joints" and t != "II":
            continue            # Tsai's model has no link compliance
        paper = PAPER[t].get(col) if col else None
        if method is None:
            v = komatsu_yoon((1.0, 0.0), *q, **args, **KY[t])["C_T"] @ F3
            got = (mm(v[0]), mm(v[1]), v[2])
            fn = lambda t=t: komatsu_yoon((1.0, 0.0), *q, **args, **KY[t])
        else:
            v = dx(r, method, **kw)
            got = (mm(v[0]), mm(v[1]), v[5])
            fn = lambda r=r, method=method, kw=kw: stiffkit.cartesian_stiffness(r, q, method=method, **kw)
        times[(t, label)] = per_call(fn)
        rows.append((t, label, paper, got, ex[t], times[(t, label)]))
d6, d6_10, row5 = T5["F=(10,0,0)"]
pick = lambda v: (1e3 * v[0], 1e3 * v[1], v[5])
for label, col, n, v in (("MSA", "MSA", 1, d6), ("FEA (10 elements/beam)", "FEA", 10, d6_10)):
    times[("V", label)] = per_call(lambda n=n: msa.Analysis(msa.subdivide(frame6, n)[0])
                                   .node_compliance(centre))
    rows.append(("V", label, (pick(row5[col]), None), pick(v), pick(d6), times[("V", label)]))

fmt = lambda v: "—" if v is None else f"{v[0]:8.4f} {v[1]:8.4f} {v[2]:8.5f}"
print(f"{'table':5} {'method':24} {'paper δx, δy, φz':>26} {'stiffkit':>26} {'exact':>26}"
      f" {'stiffkit s/config':>18} {'paper s':>8}")
for t, label, paper, got, exact, tm in rows:
    p = None if paper is None else paper[0]
    pt = "—" if paper is None or paper[1] is None else f"{paper[1]:g}"
    ts = "—" if tm is None else f"{tm:.1e}"
    print(f"{t:5} {label:24} {fmt(p):>26} {fmt(got):>26} {fmt(exact):>26} {ts:>18} {pt:>8}")
"""),
("code", r"""
# what the text below claims about the table
fast = max(v for (t, _), v in times.items() if t != "V")   # the 2R's
for t, label, paper, got, exact, tm in rows:
    if label in ("Tsai", "Component matrices", "MSA", "FEA (10 elements/beam)") and t != "V":
        np.testing.assert_allclose(got, exact, rtol=1e-9, atol=1e-12)
print(f"slowest stiffkit call on the 2R: {fast:.2e} s per configuration")
assert fast < 0.5, fast    # every stiffkit method, on a loaded shared machine
s = {"tsai": PAPER["II"]["Tsai"][1], "msa": round(PAPER["II"]["MSA"][1], 2),
     "komatsu": round(PAPER["IV"]["Komatsu/Yoon"][1], 1)}
assert s == {"tsai": 0.01, "msa": 0.18, "komatsu": 3.5}
"""),
("md", r"""
Tsai, the component matrices, MSA and the 10-element mesh all give the exact values of each
table; the Komatsu/Yoon column is the formulation as printed (deflected pose), with the δy
difference explained above. The times are printed beside the paper's (0.01 s for Tsai, 0.18 s
for MSA, 3.5 s for Komatsu/Yoon, with its 2016 tools and machine); they are this machine's at
the moment of the run, so the notebook asserts only that on the 2R every stiffkit method stays
under 0.5 s per configuration.
"""),
("code", r"""
from stiffkit.budget import compliance_budget
budget = compliance_budget(stiffkit.deflection(robot, q, w, method="vjm"))
print(budget.table())
share = {e.name: e.energy_share for e in budget.entries}
s = {"link1": f"{100 * share['link link1[0]']:.0f}"}
print(s)
assert s == {"link1": "94"}
loads = component_loads(stiffkit.deflection(robot, q, w, method="components"))
print(loads.table())
assert loads.names[0] == "joint joint1" and loads.names[2] == "joint joint2"
np.testing.assert_allclose(loads.wrenches[0][3:], [0, 0, -0.3], atol=1e-12)  # about its axis z
np.testing.assert_allclose(np.linalg.norm(loads.wrenches[0][:3]), 1.0, rtol=1e-12)
np.testing.assert_allclose(np.linalg.norm(loads.wrenches[2][:3]), 1.0, rtol=1e-12)
np.testing.assert_allclose(loads.wrenches[2][3:], 0.0, atol=1e-12)
"""),
("md", r"""
The budget says where the tip's softness comes from: the vertical link 1 bends under the
horizontal force (94 % of the deflection energy); the joint springs are a small part. The
component loads (method `components`, its matrix $A$) say what each part carries: joint 1 the
force and the 0.3 N·m moment about its axis, joint 2 the force only (the load passes through it).
"""),
]
