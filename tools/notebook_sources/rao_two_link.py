CELLS = [
("md", r"""
# Rao (2014): angular deflection of a two-link arm under its own weight — exact vs printed

Rao's arm: a vertical pylon (height $h$), two horizontal links of length $a$ on vertical joint
axes, self-weights $p$ and $q$ per unit length, an elbow actuator $P$ and a hand load $Q$, and a
shoulder shaft in two radial bearings $k_1$, $k_2$ a distance $d$ apart. The bundled model
`rao_arm` is a steel arm of realistic size (a = 0.5 m, h = 0.6 m, tubes 120/80/60 mm).

stiffkit computes the deflections with its general machinery (method `vjm`, distributed
self-weight: every tube carries $\rho A g$); the exact closed forms are in
`stiffkit.examples.rao_arm` and in `tests/test_rao.py`.
"""),
("code", r"""
import numpy as np
import stiffkit
from stiffkit.examples import rao_arm

arm = rao_arm.RaoArm()
print(f"a = {arm.a} m, h = {arm.h} m, P = {arm.P:.1f} N, Q = {arm.Q:.1f} N, "
      f"p = {arm.p:.1f} N/m, q = {arm.q:.1f} N/m, k1 = {arm.k1:.0e}, k2 = {arm.k2:.0e} N/m, d = {arm.d} m")
print("tubes (outer diameter / wall) [mm]:", {k: tuple(round(v * 1e3, 1) for v in getattr(arm, k))
                                             for k in ("pylon", "link2", "link3")})
ex, pr, sk = rao_arm.exact(arm), rao_arm.printed(arm), rao_arm.stiffkit_values()
print(f"stiffkit: shoulder φ12 = {sk['phi12']*1e3:.4f} mrad, elbow θ2 = {sk['theta2']*1e3:.4f} mrad, "
      f"tip Y = {sk['Y']*1e3:.4f} mm")
print(f"exact   : shoulder φ12 = {ex['phi12']*1e3:.4f} mrad, elbow θ2 = {ex['theta2']*1e3:.4f} mrad, "
      f"tip Y = {ex['Y']*1e3:.4f} mm")
"""),
("md", r"""
## Term by term

| term | Rao printed | exact | verdict |
|---|---|---|---|
| $M_{12}$ | $2aQ + aP + \tfrac32 a^2 q + \tfrac12 a^2 p$ | same | exact |
| pylon $\phi_{12}$ | $M_{12} h / EI_p$ | same | exact |
| bearing $\phi_{12B}$ | $\frac{16 M_{12}}{d^2}(\frac1{k_1}+\frac1{k_2})$ | $\frac{M_{12}}{d^2}(\frac1{k_1}+\frac1{k_2})$ | factor 16: misprint |
| $\delta_{12}$ | $\frac{a^3}{24EI}(8P + 24Q + 3ap + 12aq)$ | $\frac{a^3}{24EI}(8P + 20Q + 3ap + 14aq)$ | Q's moment and link 3's weight approximated |
| $\phi_{23}$ | $M_{23} a / EI$ | $\theta_2$ (adds $(P+F_3)a^2/2EI + pa^3/6EI$) | omits the end forces |
| $\delta_{23}$ | $\frac{a^3}{24EI}(8Q + 3aq)$ | same | exact |
| $\phi_{12}$ "total" | $\frac{a^2}{2EI}(2P+6Q+ap+4aq) = (M_{12}+M_{23})a/EI$ | — | a link-bending estimate, not the shoulder rotation |
"""),
("code", r"""
rows = [
    ("pylon φ12 [mrad]", pr["phi12_pylon"] * 1e3, ex["phi12_pylon"] * 1e3),
    ("bearing φ12B [mrad]", pr["phi12_bearing"] * 1e3, ex["phi12_bearing"] * 1e3),
    ("δ12 / δ2 [mm]", pr["delta12"] * 1e3, ex["delta2"] * 1e3),
    ("φ23 / θ2 [mrad]", pr["phi23"] * 1e3, ex["theta2"] * 1e3),
    ("δ23 / δ3 [mm]", pr["delta23"] * 1e3, ex["delta3"] * 1e3),
    ("Y as printed [mm]", pr["Y_as_printed"] * 1e3, ex["Y"] * 1e3),
    ("Y with pylon+bearing φ12 [mm]", pr["Y_with_shoulder"] * 1e3, ex["Y"] * 1e3),
]
print(f"{'term':<32}{'printed':>12}{'exact':>12}{'printed/exact':>15}")
for name, p_, e_ in rows:
    print(f"{name:<32}{p_:>12.5f}{e_:>12.5f}{p_ / e_:>15.3f}{(p_ / e_ - 1) * 100:>+9.0f} %")
print(f"Y with the printed shoulder rotation: {pr['Y_with_shoulder'] / ex['Y']:.1f} times the exact value")
"""),
("md", r"""
For this arm the printed bearing term alone makes the shoulder 16 times too soft, so $Y$ with
the printed shoulder rotation is about 4.5 times the exact value; the printed "total" shoulder
angle instead ignores the pylon and the bearings, and $Y$ as printed is 57 % high. The
$\delta_{12}$ and $\phi_{23}$ approximations are 8 % and −51 % off here.

## Where the compliance comes from
"""),
("code", r"""
robot = stiffkit.load_robot("rao_arm")
from stiffkit.loads import gravity_loads, load_response
from stiffkit.state import KinematicState
from stiffkit.methods.joints import joint_compliances
state = KinematicState(robot, [0, 0])
pts, lines = gravity_loads(robot, "distributed")
resp = load_response(robot, state, "hand", pts, lines, joint_compliances(robot))
total = -resp.displacement[2]
for name, v in resp.contributions.items():
    print(f"{name:<36} {-v[2]*1e3:9.5f} mm  ({-v[2]/total:6.1%})")
print(f"{'total':<36} {total*1e3:9.5f} mm")
"""),
("md", r"""
A sweep over the bearing spacing shows the designer's lever: below about 0.1 m the bearings
give more than half of the shoulder's rotation.
"""),
("code", r"""
for d_ in (0.05, 0.1, 0.2, 0.4):
    a_ = rao_arm.RaoArm(d=d_)
    e_ = rao_arm.exact(a_)
    print(f"d = {d_:4.2f} m: Y = {e_['Y']*1e3:.4f} mm, bearing share of φ12 = "
          f"{e_['phi12_bearing']/e_['phi12']:.0%}")
"""),
]
