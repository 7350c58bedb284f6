CELLS = [
("md", r"""
# Validation: the 6-RSS parallel robot of Gonçalves et al. (2016), Tables V and VI

§3.2 of Gonçalves, Carbone, Carvalho & Ceccarelli (2016) analyses a 6-RSS parallel robot: six
legs, each a blocked revolute actuator R at the base, an arm of 0.3 m, a spherical joint S, a
forearm of 0.3 m and a spherical joint S on the platform; $|b_1b_2| = |p_1p_2| = 0.076$ m;
solid steel rods of 5 mm ($E = 2\times10^{11}$ Pa, $G = 0.8\times10^{11}$ Pa); the S joints
free in rotation (eq. 57: $k_a = 0$); the load at the platform centre (node 4). Table V gives
the platform-centre displacements at $\alpha_1 = \dots = \alpha_6 = 0$ from the authors' MSA
and from an Ansys beam FEA; Table VI gives measurements on a prototype.

stiffkit bundles this robot as `rss6` (`urdf/rss6.urdf`, `urdf/rss6.stiffness.toml`, written
by `stiffkit.examples.rss6`). The paper gives no base or platform dimensions; the module
docstring lists the assumed geometry: R pairs on the three base axes ("two joints by axis"),
arms along the next axis at α = 0, a platform of three crossed segments parallel to the base
axes, and the home pose where each forearm is normal to its arm and its R axis — arms and
forearms are then the edges of a 0.3 m cube whose far corner is the platform centre.
"""),
("code", r"""
import numpy as np
import stiffkit
from stiffkit import msa
from stiffkit.examples import rss6

robot = stiffkit.load_robot("rss6")
q0 = np.zeros(robot.nq)                      # alpha1..alpha6 = 0, all loops closed
p = rss6.RSS6()
g = rss6.geometry()
print(f"paper: arm = forearm = {p.arm} m, |b1b2| = |p1p2| = {p.pair_spacing} m, rods of "
      f"{p.diameter * 1e3:.0f} mm ({p.diameter} m), E = {p.E:.1e} Pa, G = {p.G:.1e} Pa; load at node 4")
print(f"{robot.name}: nq = nv = {robot.nv} (6 blocked R, 12 universal, 3 spherical revolutes),"
      f" {len(robot.spec.closures)} spherical closures, result frame {robot.tip_frame!r}")
print("leg   R centre b [m]          arm tip a [m]          platform S p [m]")
for i in range(6):
    print(f"{i + 1}   ", *(np.array2string(v, precision=3, floatmode='fixed')
                        for v in (g.base[i], g.arm_tip[i], g.platform_point[i])))
print("platform centre H =", g.centre, "m: the far corner of a cube of side", p.arm, "m")
"""),
("md", r"""
## Table V as transcribed

The transcript of Table V has four load cases, all forces of 10 N (not unit loads) with
$M_e = 0$; it has **no torque cases**. Its title row is garbled ("Compi ited displacem ents of
node e 4 ..."), the numbers are legible. They are self-consistent: the $F_y$ row is the $F_x$
row mapped by the rotation $R_3$ of 120° about the diagonal $(1, 1, 1)$ (x → y → z), and the
last row is the sum of the first three, to the printed rounding. This symmetry about the cube
diagonal — not about a vertical axis — is what the cube-corner layout has.
"""),
("code", r"""
R3 = rss6.symmetry_rotation()
print(f"R3: rotation by {np.degrees(np.arccos((np.trace(R3) - 1) / 2)):.0f} deg; it keeps the "
      f"diagonal (1, 1, 1): {np.allclose(R3 @ np.ones(3), np.ones(3))}; forces in Table V: "
      f"{sorted({f for r in rss6.TABLE_V.values() for f in r['force']})} N")
T = np.kron(np.eye(2), R3)
names = ["dx [m]", "dy [m]", "dz [m]", "phix [rad]", "phiy [rad]", "phiz [rad]"]
rows = list(rss6.TABLE_V)
for col in ("MSA", "FEA"):
    x, y, z, xyz = (np.array(rss6.TABLE_V[r][col]) for r in rows)
    print(f"{col}: Fy row == R3 (Fx row): {np.array_equal(T @ x, y)},"
          f" Fz row == R3 (Fy row): {np.array_equal(T @ y, z)},"
          f" max |sum - (10,10,10) row| = {np.abs(x + y + z - xyz).max():.1e}")
"""),
("md", r"""
## stiffkit's bundled model (free S joints, rigid platform) against Table V

`deflection(..., method="msa")` at the platform centre for the four load cases of Table V and,
beyond the table, unit torques.
"""),
("code", r"""
def table(label, computed, paper=None):
    # stiffkit's displacement beside Table V's; round-off zeros (below 1e-9 of the largest
    # entry) print as 0 and get no ratio
    computed = np.where(np.abs(computed) < 1e-9 * np.abs(computed).max(), 0.0, computed)
    print(label)
    print(f"  {'':10s} {'stiffkit':>11s}" + (f" {'paper MSA':>11s} {'paper FEA':>11s}"
                                            f" {'ratio':>7s}" if paper else ""))
    for k, n in enumerate(names):
        line = f"  {n:10s} {computed[k]:11.6f}" if computed[k] else f"  {n:10s} {0:11d}"
        if paper:
            m, f = paper["MSA"][k], paper["FEA"][k]
            ratio = f"{computed[k] / m:7.2f}" if computed[k] else f"{'-':>7s}"
            line += f" {m:11.6f} {f:11.6f} {ratio}"
        print(line)

free = {}
for key, row in rss6.TABLE_V.items():
    w = np.concatenate([row["force"], np.zeros(3)])
    free[key] = stiffkit.deflection(robot, q0, w, method="msa").displacement
    table(f"F = {row['force']} N, M = 0", free[key], row)
for k, axis in enumerate("xyz"):
    w = np.zeros(6)
    w[3 + k] = 1.0
    table(f"M{axis} = 1 N·m (not in Table V)", stiffkit.deflection(robot, q0, w, method="msa").displacement)

paper_x, free_x = np.array(rss6.TABLE_V["F=(10,0,0)"]["MSA"]), free["F=(10,0,0)"]
print(f"\nFx = 10 N, along the load: free-S model {free_x[0] * 1e3:.2f} mm, Table V "
      f"{paper_x[0] * 1e3:.3f} mm: {free_x[0] / paper_x[0]:.2f} times")
largest_rotation = max(np.abs(r["MSA"][3:]).max() for r in rss6.TABLE_V.values())
print(f"Table V: off-axis translations {paper_x[1] * 1e3:.3f} mm, rotations under a force up to "
      f"{largest_rotation * 1e3:.3f} mrad; free-S model: |off-axis| / |along the load| = "
      f"{np.abs(free_x[1:]).max() / free_x[0]:.0e} (round-off)")
"""),
("md", r"""
The magnitudes differ by much more than rounding:

* along the load, stiffkit's free-S model moves **3.38 times** as far as Table V
  (7.33 mm against 2.168 mm for 10 N);
* the off-axis translations (−0.532 mm in the paper) and all rotations under a force (up to
  5.384 mrad in the paper) are **zero** in stiffkit, to round-off.

The zeros are not a numerical accident. With S joints free in rotation each forearm is a
two-force member: a leg is one elastic constraint along its forearm, of stiffness
$k = 1/(L^3/3EI + L/EA)$ here (the arm bends as a cantilever under the forearm's force). The
two legs of a pair are parallel (equal spacings $|b_1b_2| = |p_1p_2|$ make a parallelogram)
and sit at $\pm s$ from the centre, so their moments about the centre cancel and a force at the
centre turns nothing; at the home pose the forearms run along the cube's edges and
$C = \mathrm{diag}(I/2k,\ I/(2ks^2))$. `tests/test_rss6.py` checks this closed form, a
hand-built structure and the symmetry.

The one free dimension of the layout, the base offset $c$ of the R pairs, does not rescue the
free-S model: over the range of $c$ below the force–rotation coupling stays zero (the
parallelogram argument holds for every $c$), and the compliance along the load stays 3.4 to
3.7 times Table V's.
"""),
("code", r"""
per_newton = paper_x / 10.0
print(f"{'c [m]':>6s} {'h [m]':>7s}   free S: dx/Fx  dy/Fx  max|C_rt|    welded: dx/Fx  dy/Fx  phiz/Fx   [mm/N, mrad/N]")
free_ratio = []
for c in (0.1, 0.15, 0.2, 0.25, 0.3, 0.35):
    pc = rss6.RSS6(base_offset=c)
    Cf = rss6.closed_form_compliance(pc)
    st, centre = rss6.structure(pc, s_joints="weld", platform="rods")
    Cw = msa.Analysis(st).node_compliance(centre)
    free_ratio.append(Cf[0, 0] / per_newton[0])
    print(f"{c:6.2f} {rss6.platform_height(pc):7.4f}   {Cf[0, 0]*1e3:13.4f} {Cf[1, 0]*1e3:6.4f}"
          f" {np.abs(Cf[3:, :3]).max():10.1e}    {Cw[0, 0]*1e3:13.4f} {Cw[1, 0]*1e3:6.4f}"
          f" {Cw[5, 0]*1e3:8.4f}")
print(f"Table V (MSA), per N:{'':19s}{per_newton[0]*1e3:.4f} {per_newton[1]*1e3:.4f}   (phiz/Fx {per_newton[5]*1e3:.4f})")
print(f"free S along the load over this sweep: {min(free_ratio):.1f} to {max(free_ratio):.1f} times Table V")
"""),
("md", r"""
## What model Table V describes

The paper's MSA model (§3.2.3) has 19 nodes with 6 DOFs, an 18 × 12 connectivity matrix (18
two-node elements of 12 DOFs) and a 78 × 78 stiffness matrix after fixing the six R nodes. 19
nodes are exactly the six R points, six arm tips, six platform S points and the centre; 18
elements are six arms, six forearms and six half-segments of the platform. In its 2R example
(Fig. 4) the paper models a joint as two coincident nodes; here there are none, so the arm and
the forearm share a node at each S joint and, with no element end releases mentioned, the frame
is **welded** there, eq. 57 notwithstanding. The platform's "three crossed segments" are beams;
the paper says "the segments are built of steel ... 0.005 m diameter".

That frame, at the bundled geometry, is `rss6.structure(s_joints="weld", platform="rods")`:
"""),
("code", r"""
st, centre = rss6.structure(s_joints="weld", platform="rods")
points = np.unique(st.nodes.round(9), axis=0)
fixed = len(st.supports)
print(f"welded frame: {len(points)} distinct node positions, {st.n_elements} two-node elements "
      f"of {2 * 6} DOFs, {6 * len(points)} DOFs, {6 * (len(points) - fixed)} after fixing the "
      f"{fixed} R nodes; platform half-segments {p.pair_spacing / 2} m")
C_paper_model = msa.Analysis(st).node_compliance(centre)
worst = 0.0
for key, row in rss6.TABLE_V.items():
    w = np.concatenate([row["force"], np.zeros(3)])
    d = C_paper_model @ w
    worst = max(worst, np.abs(d - np.array(row["MSA"])).max())
    table(f"welded frame, rod platform: F = {row['force']} N", d, row)
print(f"largest difference from the MSA column: {worst:.1e} (half a printed unit: 5e-7)")

def along_load(s_joints, platform):
    st_, c_ = rss6.structure(s_joints=s_joints, platform=platform)
    return msa.Analysis(st_).node_compliance(c_)[0, 0]

for s_joints in ("weld", "spherical"):
    rods, rigid = along_load(s_joints, "rods"), along_load(s_joints, "rigid")
    print(f"S joints {s_joints!r}: rod platform against a rigid one, along the load: "
          f"{(rods / rigid - 1) * 100:+.1f} %")
"""),
("md", r"""
Every printed digit of Table V's MSA column is reproduced (differences up to 2.8e-07, below
half a unit of the last printed digit, 5e-7). The rod platform matters mainly in the welded
frame (+7.7 % along the load against a rigid platform); with free S joints its rods only add
their short cantilevers (0.038 m against the arms' 0.3 m) in series with each leg, +0.2 %.

## What was chosen by comparing with Table V, and what was not

Taken from the paper without looking at Table V: the lengths, spacings, rod section and
moduli, the load point, and the reading of its layout in words (R pairs on the base axes, arms
along the next axis, a platform of crossed segments). Chosen by comparing with Table V — three
discrete choices, each consistent with the paper's text but decided by the comparison:

* **the base offset $c$**, which the paper does not give: $c = 0.15$ m was tried first, the
  sweep above showed the welded frame approaching Table V near $c = L$, and $c = L$ is also
  what the home-pose assumption (each forearm normal to its arm) gives;
* **welded S joints**, as the 19-node count implies, although eq. 57 states them free;
* **a platform of the same rods**, not a rigid one.

No continuous parameter was adjusted to make digits agree, and none of the alternatives
matches all components; `tests/test_rss6.py` checks the same:
"""),
("code", r"""
def worst_miss(pc=rss6.RSS6(), **kwargs):
    st_, c_ = rss6.structure(pc, **kwargs)
    C_ = msa.Analysis(st_).node_compliance(c_)
    return max(np.abs(C_ @ np.concatenate([r["force"], np.zeros(3)]) - r["MSA"]).max()
               for r in rss6.TABLE_V.values())

L = p.arm
print("largest |difference| from Table V's MSA column over all rows and components:")
for dc in (-1e-3, -1e-4, 0.0, 1e-4, 1e-3):
    print(f"  welded, rods, c = L {dc * 1e3:+.1f} mm: {worst_miss(rss6.RSS6(base_offset=L + dc), s_joints='weld', platform='rods'):.1e}")
for s_joints, platform in (("weld", "rigid"), ("spherical", "rods"), ("spherical", "rigid")):
    print(f"  {s_joints}, {platform}, c = L: {worst_miss(s_joints=s_joints, platform=platform):.1e}")
"""),
("md", r"""
Only $c = L$ with welded joints and rod platform is within half a printed unit: $c$ off by
0.1 mm already misses by 2.6e-06 to 2.9e-06 (five printed units), a rigid platform by 3.8e-04,
free S joints by 6.2e-03. Five independent numbers of Table V (δx, δy = δz, φx, φy,
φz at four digits) agree with one discrete combination: strong evidence that this frame is the
paper's model, not a fit.

So the comparison comes down to the joint model:

| platform centre, $F_x$ = 10 N | δx [mm] | δy = δz [mm] | φx, φy, φz [mrad] |
|---|---|---|---|
| Table V, MSA | 2.168 | −0.532 | 0.857, 1.701, −5.384 |
| welded frame, rod platform (stiffkit msa) | 2.168 | −0.532 | 0.857, 1.701, −5.384 |
| bundled `rss6`: free S joints, rigid platform | 7.334 | 0 | 0, 0, 0 |
"""),
("code", r"""
rows = {"Table V, MSA": paper_x, "welded frame, rod platform": C_paper_model @ [10, 0, 0, 0, 0, 0],
        "bundled rss6 (free S, rigid platform)": np.where(np.abs(free_x) < 1e-12, 0.0, free_x)}
for label, d in rows.items():
    print(f"{label:<40} dx {d[0]*1e3:.3f} mm, dy = dz {d[1]*1e3:.3f} mm, "
          f"phi {np.round(d[3:] * 1e3, 3).tolist()} mrad")
fea = np.array([r["FEA"] for r in rss6.TABLE_V.values()])
msa_col = np.array([r["MSA"] for r in rss6.TABLE_V.values()])
rel = np.abs(fea - msa_col) / np.abs(msa_col) * 100
print(f"FEA against MSA column: {rel.min():.1f} to {rel.max():.1f} %")
print(f"free-S model along the load: {free_x[0] / paper_x[0]:.2f} times the welded frame's")
"""),
("md", r"""
* **Joint model.** Welding the S joints makes the forearms carry bending and the legs carry
  moments: 3.38 times stiffer along the load, and the chiral layout (all arms turn the same
  way round the diagonal) then couples force and rotation. With free S joints, as the paper
  states them and as stiffkit's model has them, that coupling is exactly zero at the centre.
* **Geometry the paper leaves out.** The agreement to all digits says the assumed layout is
  the paper's, at least up to what Table V can see; the sweep shows how much a different $c$
  would change the numbers.
* **FEA mesh.** The FEA column differs from the MSA column by 0.1–1.5 %. Dividing each member
  into 10 beam elements (the paper's mesh) cannot explain it: for Euler–Bernoulli beams loaded
  at their ends one element per member is already exact (stiffkit's single-element frame
  reproduces the MSA column exactly). Shear deformation of 5 mm rods (Ansys' default Timoshenko
  beams) is $3EI/(\kappa G A L^2)$ = 1.5e-04 of the bending over 0.3 m and 0.92 % over the
  38 mm platform rods, which carry a small share; the rest comes from FEA details the paper
  does not give.
"""),
("code", r"""
nu = p.E / (2 * p.G) - 1                               # 0.25 from E and G
kappa = 6 * (1 + nu) / (7 + 6 * nu)                    # Cowper, solid circle
for length in (p.arm, p.pair_spacing / 2):
    ratio = 3 * p.E * p.inertia / (kappa * p.G * p.area * length**2)
    print(f"shear / bending compliance of a {length * 1e3:.0f} mm cantilever rod: {ratio:.1e} ({ratio * 100:.2g} %)")
"""),
("md", r"""
## Table VI: the prototype's measurements

Table VI lists dial-indicator measurements of the platform points (nodes 3, 5, 11, 17) in
$z_b$ (its column header says $\delta_y$) under weights P1, P2, P3 at the centre, beside the
MSA values; `rss6.TABLE_VI` holds the transcription. Fig. 8(b)'s node numbering and the test
bed's load direction are not in the transcript, so stiffkit does not compare node by node; what
can be checked is the table itself and the size of the displacements per newton:
"""),
("code", r"""
loads = np.array(rss6.TABLE_VI_LOADS) * 9.81             # N (g = 9.81 m/s², as the paper)
print(f"P1, P2, P3 = {rss6.TABLE_VI_LOADS} kg = {np.round(loads, 1).tolist()} N")
print(f"{'node':>4} {'load':>4} {'MSA [mm]':>9} {'measured':>9} {'std':>6} {'error %':>8} "
      f"{'paper %':>8} {'linear MSA':>11} {'measured/N':>11}")
errors, per_n = [], []
for node, row in rss6.TABLE_VI.items():
    for k in range(3):
        m, x = row["MSA"][k], row["measured"][k]
        err = abs(x - m) / m * 100
        errors.append(err)
        per_n.append(x / loads[k])
        linear = row["MSA"][0] * loads[k] / loads[0]
        print(f"{node:>4} {'P' + str(k + 1):>4} {m:9.3f} {x:9.3f} {row['std'][k]:6.3f} {err:8.2f} "
              f"{row['error_percent'][k]:8} {linear:11.3f} {x / loads[k]:11.3f}")
measured = np.array([r["measured"] for r in rss6.TABLE_VI.values()])
msa_vi = np.array([r["MSA"] for r in rss6.TABLE_VI.values()])
print(f"measured {measured.min():.1f} to {measured.max():.1f} mm for {loads.min():.1f} to "
      f"{loads.max():.1f} N; largest |measured - MSA| / MSA {max(errors):.1f} % (the paper: less than 9 %)")
print(f"per newton: measured {min(per_n):.2f} to {max(per_n):.2f} mm/N, Table VI's MSA "
      f"{(msa_vi / loads).min():.2f} to {(msa_vi / loads).max():.2f} mm/N; at the centre along the load: "
      f"welded frame {C_paper_model[0, 0] * 1e3:.3f} mm/N, free-S model {free_x[0] / 10 * 1e3:.3f} mm/N "
      f"({free_x[0] / 10 / max(per_n) * 1e3:.1f} to {free_x[0] / 10 / min(per_n) * 1e3:.1f} times the measured)")
"""),
("md", r"""
* The error column is |measured − MSA| / MSA, recomputed here to its printed rounding except
  node 5 under P2 (the columns give 1.59 %, the paper prints 1.7 %); the largest error, 8.5 %,
  is below the 9 % the paper states.
* The MSA column is linear in the load, as a linear model must be, except node 3 under P3:
  3.438 mm is printed where 3.096 mm follows from P1 and P2 (the value printed for node 5);
  the paper's error column (6.5 %) is computed from the inconsistent value.
* The measured displacements (1.9 to 3.7 mm for 9.7 to 14.6 N) are 0.19 to 0.25 mm/N, the
  size of the welded frame at the centre (0.217 mm/N; Table VI's MSA values of the platform
  points, 0.21 to 0.23 mm/N), while the free-S model's 0.733 mm/N is 2.9 to 3.8 times the
  measured. So either the
  prototype's S joints are far from free under these loads (friction, preload, joint
  stiffness eq. 57 does not state) or its geometry differs from the one assumed here; the
  transcript cannot tell which.

**Summary.** stiffkit reproduces Table V exactly when it is given the model Table V was
computed with (a welded 19-node frame at the assumed geometry, the three choices above made by
comparing with Table V). The bundled `rss6` keeps the mechanics the paper describes — free S
joints, rigid platform — and is 3.38 times softer along the load with no force–rotation
coupling; that difference is the joint model, not the geometry or the mesh.
"""),
]
