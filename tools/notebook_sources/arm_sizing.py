from pathlib import Path

# The example config is embedded when the notebook is generated, so the notebook runs from an
# installed stiffkit too (tests/test_design_config.py checks the copy matches the file).
EXAMPLE = (Path(__file__).resolve().parents[2] / "examples" / "arm_sizing.toml").read_text()

CELLS = [
("md", r"""
# Arm sizing: the lightest link tubes for a tip deflection limit over the workspace

The planar 2R arm of Gonçalves et al. (2016) (`planar_2r`: two 0.3 m steel links), working in a
vertical plane (y up), carries a rated payload of 2 kg at its tip. Its joints get harmonic-drive
class springs (2·10⁴ N·m/rad) and its links become steel tubes whose outer diameters
$D_1, D_2 \in [10, 30]$ mm and walls $t_1, t_2 \in [1, 4]$ mm are to be chosen so that the
links are **as light as possible** while the tip moves **at most 1 mm anywhere in the
workspace** — here the two outstretched horizontal poses plus a seeded sample of 16
configurations drawn uniformly within the joint limits (why the two poses are there is shown
below):

$$\min_{D,t}\ m = \sum_l \rho A_l L_l \quad\text{s.t.}\quad
\max_i \lVert \delta p(q_i) \rVert \le 1\ \text{mm},\qquad
\delta x(q_i) = \Big(J K_\theta^{-1} J^T + \sum_e X_e C_e X_e^T\Big)\, w .$$

The problem is the example config `examples/arm_sizing.toml` of `stiffkit optimize`:
"""),
("code", 'config_text = r"""\n' + EXAMPLE + '"""'),
("code", r"""
import dataclasses
import numpy as np
import matplotlib.pyplot as plt
import stiffkit
from stiffkit.design import plot_convergence, plot_pareto
from stiffkit.design import DesignConfig, optimize_design

cfg = DesignConfig.from_toml(config_text, source="examples/arm_sizing.toml")
ws = cfg.system.workspace
model = stiffkit.load_robot("planar_2r").model          # link lengths from the URDF's joint origins
link_lengths = [float(np.linalg.norm(model.jointPlacements[2].translation)),
                float(np.linalg.norm(model.frames[model.getFrameId("tip")].placement.translation))]
print("link lengths [m]:", link_lengths, "; variables [mm]:",
      {v.name: (v.low * 1e3, v.high * 1e3) for v in cfg.variables})
print(f"{len(ws)} configurations [deg]:", np.degrees(ws.configurations).round(0).tolist())
print("rated load w [N, N·m]:", ws.wrench.tolist())
"""),
("md", r"""
## The genetic algorithm

`optimize_design` runs pymoo's GA on the model directly: every candidate is a new spec built
with `dataclasses.replace` and `robot.with_spec`, evaluated at the 18 configurations (the
Jacobians and element transforms are computed once and reused, only the springs and section
compliances change). A larger population than the example's makes the answer robust to the
seed.
"""),
("code", r"""
ga_cfg = dataclasses.replace(cfg, optimizer=dataclasses.replace(cfg.optimizer, pop_size=100,
                                                                generations=50))
ga = optimize_design(ga_cfg, seed=0)
print(ga.table())
plot_convergence(ga.result);
"""),
("md", r"""
## A gradient optimiser on the same problem

The maximum over the sample has kinks where the worst configuration changes, so SLSQP gets the
smooth form of the same problem: one constraint per configuration,
$\lVert \delta p(q_i) \rVert \le 1$ mm for every $i$ (variables in mm for good scaling).
"""),
("code", r"""
from scipy.optimize import minimize as scipy_minimize

names = [v.name for v in cfg.variables]
lo = np.array([v.low for v in cfg.variables]) * 1e3
hi = np.array([v.high for v in cfg.variables]) * 1e3

def design(z):
    return dict(zip(names, np.asarray(z) * 1e-3))

def mass(z):
    return cfg.evaluate(design(z), ["mass"])["mass"]

def tip_deflections(z):
    robot = cfg.system.with_values(cfg.assignments(design(z)))
    return np.linalg.norm(ws.deflections(robot)[:, :3], axis=1)

def slsqp(limit, x0=(lo + hi) / 2):
    return scipy_minimize(mass, x0, method="SLSQP", bounds=list(zip(lo, hi)),
                          constraints=[{"type": "ineq", "fun": lambda z: (limit - tip_deflections(z)) / limit}],
                          options={"ftol": 1e-12, "maxiter": 200})

sol = slsqp(1e-3)
x_ga = np.array([ga.designs[0][n] for n in names]) * 1e3
print(f"{'':8}" + "".join(f"{n + ' [mm]':>11}" for n in names) + f"{'mass [kg]':>12}{'max δ [mm]':>12}")
for label, z in (("GA", x_ga), ("SLSQP", sol.x)):
    print(f"{label:<8}" + "".join(f"{v:>11.3f}" for v in z)
          + f"{mass(z):>12.5f}{tip_deflections(z).max() * 1e3:>12.5f}")
print(f"GA mass is {(mass(x_ga) / sol.fun - 1) * 100:+.2f} % from SLSQP's; SLSQP: {sol.message}, "
      f"{sol.nit} iterations (about {round(sol.nit, -1)}), {sol.nfev} mass evaluations (about "
      f"{round(sol.nfev, -2)}); GA: {ga.result.n_evals} evaluations")
"""),
("md", r"""
**GA against SLSQP.** Both reach the same design, the deflection constraint active; with this
population and generation count the GA's mass is 0.12 % above SLSQP's at seed 0
(`tests/test_design_config.py` checks 1 % at seed 0; a smaller population, such as the
example's, lands farther away). SLSQP needs about 20 iterations (about 100 mass evaluations,
gradients by finite differences) against the GA's 5000 — because this problem is smooth; the
GA takes catalogue sizes and non-smooth maxima as they come.

Why the bounds are active: a tube's mass grows like $D\,t$ but its bending stiffness like
$D^3 t$, so for a given stiffness the largest diameter is the lightest, and the walls go as thin
as allowed where the stiffness is not needed (link 2, which carries the smaller bending moment).
Where the millimetre goes, at the worst configuration:
"""),
("code", r"""
from stiffkit.budget import compliance_budget

best = cfg.system.with_values(cfg.assignments(ga.designs[0]))
worst = int(np.argmax(tip_deflections(x_ga)))
q = ws.configurations[worst]
print(f"worst configuration q = {np.degrees(q).round(1)} deg")
print(compliance_budget(stiffkit.deflection(best, q, ws.wrench, method="vjm")).table())
"""),
("md", r"""
## Is a sample enough? A dense check

A random sample can miss the worst pose. Optimising on the 16 random configurations alone (the
config without its `configurations` line) and checking the result on a 5° grid of the whole
joint space:
"""),
("code", r"""
from stiffkit.design.quantities import WorkspaceSample

grid = np.linspace(-3.14159, 3.14159, 73)
print(f"grid step {np.degrees(grid[1] - grid[0]):.1f} deg, {len(grid)**2} configurations")
dense = WorkspaceSample(ws.robot, np.array([[a, b] for a in grid for b in grid]), ws.wrench)

def dense_max(x):
    d = np.linalg.norm(dense.deflections(cfg.system.with_values(cfg.assignments(x)))[:, :3], axis=1)
    return d.max(), np.degrees(dense.configurations[d.argmax()])

random_only = DesignConfig.from_toml(config_text.replace(
    "configurations = [[0.0, 0.0], [3.14159, 0.0]]\n", ""))
ws_random = random_only.system.workspace
sol_random = scipy_minimize(
    mass, (lo + hi) / 2, method="SLSQP", bounds=list(zip(lo, hi)),
    constraints=[{"type": "ineq", "fun": lambda z: 1 - np.linalg.norm(ws_random.deflections(
        random_only.system.with_values(random_only.assignments(design(z))))[:, :3], axis=1) / 1e-3}],
    options={"ftol": 1e-12, "maxiter": 200})
for label, z in (("random sample only", sol_random.x), ("with the outstretched poses", sol.x)):
    dmax, where = dense_max(design(z))
    print(f"{label:<28} mass {mass(z):.4f} kg, dense-grid max deflection {dmax * 1e3:.3f} mm at q = {where.round(0)} deg"
          f" ({round((dmax / 1e-3 - 1) * 100):+d} % against the 1 mm limit)")
"""),
("md", r"""
Sized on the random sample alone, the arm is 16 % too soft at the outstretched horizontal pose,
the worst case for a vertical load (every joint and link then carries the largest moment), which
the random sample missed. With those poses in the sample the design holds on the whole
grid. For a new load case, check the optimum densely (or add the poses an engineer knows to be
critical) before trusting a sampled maximum.

## Mass against deflection: the Pareto front

Without the limit, mass and the worst-case deflection conflict. NSGA-II on both objectives
(deflections up to 3 mm, the range of interest), and SLSQP started from five of the front's
designs with the limit set to that design's deflection, as a check of how close the front is:
"""),
("code", r"""
text = config_text[:config_text.index("[[constraints]]")] + (
    '[[objectives]]\nquantity = "deflection_max"\n\n[[constraints]]\nquantity = "deflection_max"\n'
    'max = 3.0e-3\n\n[optimizer]\nalgorithm = "nsga2"\npop_size = 60\ngenerations = 80\nseed = 0\n')
front = optimize_design(DesignConfig.from_toml(text), seed=0)
m_front = np.array([v["mass"] for v in front.values])
d_front = np.array([v["deflection_max"] for v in front.values])
ax = plot_pareto(front.result)
print(f"{len(m_front)} front designs, deflection {d_front.min()*1e3:.2f} to {d_front.max()*1e3:.2f} mm")
print(f"{'max δ [mm]':>11}{'front [kg]':>12}{'SLSQP [kg]':>12}{'gap':>8}")
for k, i in enumerate(np.linspace(0, len(m_front) - 1, 5).round().astype(int)):
    x0 = np.array([front.designs[i][n] for n in names]) * 1e3
    check = slsqp(d_front[i], x0)
    ax.plot(check.fun, d_front[i], "k+", markersize=12, mew=2,
            label="SLSQP at the same deflection" if k == 0 else "_nolegend_")
    print(f"{d_front[i]*1e3:>11.3f}{m_front[i]:>12.4f}{check.fun:>12.4f}{(m_front[i] / check.fun - 1) * 100:>7.1f}%")
ax.plot([ga.values[0]["mass"]], [ga.values[0]["deflection_max"]], "r*", markersize=12, label="GA, limit 1 mm")
ax.legend(); ax.grid(True)
k1, k2 = 2.0e4, 2.0e4                                   # N·m/rad, the config's joint springs
F, (L1, L2) = -ws.wrench[1], link_lengths
print(f"NSGA-II: {front.result.n_evals} evaluations; joint springs alone at the outstretched pose: "
      f"F (L1 + L2)² / k1 + F L2² / k2 = {(F * (L1 + L2)**2 / k1 + F * L2**2 / k2) * 1e3:.2f} mm")
"""),
("md", r"""
The front falls steeply and then flattens towards the joints' share: with rigid links the joint
springs alone still deflect the outstretched tip by $F (L_1 + L_2)^2 / k_1 + F L_2^2 / k_2 =
0.44$ mm, which no tube removes, so each step towards it costs more mass. NSGA-II spends its
4800 evaluations on the whole curve rather than on one point, so its designs sit a few per cent
above the point optima of SLSQP (the table's gap); for the one design to build, a single-objective
run (or SLSQP on the smooth form) at the chosen limit is the sharper tool, and the front says
which limit is worth its mass.
"""),
]
