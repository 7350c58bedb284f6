from pathlib import Path

# The example config is embedded when the notebook is generated, so the notebook runs from an
# installed stiffkit too (tests/test_design_config.py checks the copy matches the file).
EXAMPLE = (Path(__file__).resolve().parents[2] / "examples" / "slider_crank.toml").read_text()

CELLS = [
("md", r"""
# Slider crank: reactions → sixth-order response surfaces with ANOVA → genetic algorithms

Venu & Sastry (2013, *IJCER* 3(7)) compute the dynamic pin reactions of a slider crank in
MATLAB (crank $r = 3.5$ in, rod $l = 10$ in, rod 5.5 lb, piston 6.3 lb, 1000 rpm), fit each
reaction with a sixth-order polynomial in the crank angle in Design-Expert (ANOVA, R², adjusted
and predicted R², PRESS, C.V. %), and pass the four polynomials to MATLAB's multi-objective GA.
This notebook does the same with stiffkit, end to end, checks the fits against the paper's
numbers, says what the paper's GA actually optimises, and then asks a design question of the
same mechanism that a GA can answer.

stiffkit works in SI (N); the paper prints gram-force. Reactions are the forces on the rod:
`Bx, By` from the crank at the crank pin B, `Dx, Dy` from the piston at the piston pin D, with
x along the stroke (`stiffkit.mechanisms.slider_crank`).
"""),
("code", r"""
import numpy as np
import matplotlib.pyplot as plt
from stiffkit.mechanisms import slider_crank_reactions
from stiffkit.design import (Continuous, DesignProblem, minimize, plot_convergence,
                             plot_pareto, response_surface)

R_IN, L_IN, ROD_LB, PISTON_LB, RPM = 3.5, 10.0, 5.5, 6.3, 1000.0   # the paper's inputs
IN, LB = 0.0254, 0.45359237                             # m per inch, kg per lb (exact)
print(f"paper: r = {R_IN} in, l = {L_IN:.0f} in, rod {ROD_LB} lb, piston {PISTON_LB} lb, {RPM:.0f} rpm;"
      f" stiffkit's SI defaults: r = {0.0889} m, l = {0.254} m, rod 2.495 kg, piston 2.858 kg "
      f"({ROD_LB * LB:.4f} and {PISTON_LB * LB:.4f} kg exactly)")
theta = np.arange(0.0, 361.0, 1.0)                      # crank angle [deg]
rev = slider_crank_reactions(np.radians(theta), rpm=RPM)
fig, ax = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
for name in ("Bx", "By"):
    ax[0].plot(theta, getattr(rev, name), label=name)
for name in ("Dx", "Dy"):
    ax[1].plot(theta, getattr(rev, name), label=name)
for a, pin in zip(ax, ("crank pin B", "piston pin D")):
    a.set_xlabel("θ [deg]"); a.set_title(pin); a.legend(); a.grid(True)
ax[0].set_ylabel("force on the rod [N]")
B, D = np.hypot(rev.Bx, rev.By), np.hypot(rev.Dx, rev.Dy)
print(f"peak |B| = {B.max():.1f} N at θ = {theta[B.argmax()]:.0f}°, "
      f"peak |D| = {D.max():.1f} N at θ = {theta[D.argmax()]:.0f}°")
"""),
("md", r"""
## 1. The paper's fits, reproduced

The paper's MATLAB script runs `theta = 0:10:180` (19 runs: its ANOVA's "Cor Total" has 18
degrees of freedom), and its piston moves along *y* (`Dy = -mp*a_D`), so its `Bx, By, Dx, Dy`
are stiffkit's `By, Bx, Dy, Dx`. Fitting the same 19 runs with
`response_surface(theta, F, degree=6)` gives the paper's fit statistics to every digit printed.
R², adjusted R², predicted R² and C.V. % do not depend on the force unit; PRESS (in gf²)
does, so it is computed here with the paper's own inputs — masses in lb, forces in grams-force
with its g = 386.4 in/s² — and, beside it, with stiffkit's bundled SI defaults:
"""),
("code", r"""
GF = 0.00980665                                         # N per gram-force (standard g)
G_IN = 386.4                                            # in/s², the paper's g
half = np.arange(0.0, 181.0, 10.0)
print(f"{len(half)} runs, θ = {half[0]:.0f}:{half[1] - half[0]:.0f}:{half[-1]:.0f} deg, "
      f"Cor Total with {len(half) - 1} degrees of freedom")
res = slider_crank_reactions(np.radians(half), rpm=RPM)
res_paper = slider_crank_reactions(np.radians(half), rpm=RPM, rod_mass=ROD_LB * LB,
                                   piston_mass=PISTON_LB * LB)
gf_paper = 1000.0 / (G_IN * IN)                         # the paper's grams-force per newton
# paper response: (stiffkit's name, R², adj R², pred R², C.V. %, PRESS [gf²]) as transcribed
paper = {"R1": ("By", 0.9997, 0.9996, 0.9968, 2.33, "2.93E+8"),
         "R2": ("Bx", 1.0000, 1.0000, 1.0000, None, "1.37E+8"),
         "R3": ("Dy", 0.9996, 0.9993, 0.9945, 9.43, "2.91E+8"),
         "R4": ("Dx", 1.0000, 1.0000, 0.9999, None, "5.2E+7")}
print(f"{'':4}{'':4}{'R²':>16}{'adj R²':>16}{'pred R²':>16}{'C.V. %':>14}"
      f"{'PRESS [gf²]: paper inputs':>28}{'zeros dropped':>15}{'SI defaults':>13}")
for key, (name, r2, adj, pred, cv, press) in paper.items():
    fit = response_surface(half, getattr(res_paper, name) * gf_paper, degree=6, names=["A"])
    si = response_surface(half, getattr(res, name) / GF, degree=6, names=["A"])
    cv_text = f"{cv:>6}" if cv is not None else "     —"
    dropped = format(fit.press, ".3E").replace("0", "")   # as the transcript prints it
    print(f"{key:<4}{name:<4}{fit.r2:>8.4f} ({r2:.4f}){fit.adj_r2:>8.4f} ({adj:.4f})"
          f"{fit.pred_r2:>8.4f} ({pred:.4f}){fit.cv_percent:>7.2f} ({cv_text})"
          f"{format(fit.press, '.3E'):>12} ({press}){dropped:>15}{format(si.press, '.3E'):>13}")
    if key == "R1":
        r1_ratio = si.press / fit.press
print(f"R4's PRESS at three digits: {fit.press:.2E}; R1's PRESS with the SI defaults is "
      f"{(r1_ratio - 1) * 100:.1f} % above the one with the paper's inputs")
"""),
("md", r"""
Paper values in brackets. All R² columns and both legible C.V. % agree. PRESS has one
explanation: the transcription of the paper drops every digit 0 (`theta=[:1:18]` for
`0:10:180`; `tests/test_slider_crank.py` reads all of its ANOVA that way). With the paper's
inputs stiffkit's PRESS is 2.903E+08, 1.037E+08 and 2.901E+08 for R1–R3, which print as the
transcript's 2.93E+8, 1.37E+8 and 2.91E+8 once their zeros are dropped; R4's 5.019E+07 would
print 5.19E+7, while the transcript has 5.2E+7, i.e. 5.02E+7 at three digits. With the
bundled SI defaults (2.495 kg and 2.858 kg, the standard gram-force) R1's PRESS is 2.908E+08,
0.2 % higher: the SI defaults round the paper's masses and g.

## 2. Sixth-order surfaces over the whole revolution, with their ANOVA

Over a full revolution (0–360° in 10° steps, 37 runs) the same models read:
"""),
("code", r"""
full = np.arange(0.0, 361.0, 10.0)
res = slider_crank_reactions(np.radians(full), rpm=RPM)
fits = {}
for name in ("Bx", "By", "Dx", "Dy"):
    fits[name] = response_surface(full, getattr(res, name), degree=6, names=["A"])
    print(f"=== {name} [N], A = θ [deg] ===")
    print(fits[name].summary())
    print()
r2 = [f.r2 for f in fits.values()]
half_pred = [response_surface(half, getattr(res_paper, n), degree=6, names=["A"]).pred_r2
             for n in fits]
print(f"{len(full)} runs over the revolution: R² from {min(r2):.2f} to {max(r2):.3f}, Dy's predicted "
      f"R² {fits['Dy'].pred_r2:.2f}; on the half revolution predicted R² at least "
      f"{np.floor(min(half_pred) * 1e3) / 1e3:.3f} (rounded down)")
"""),
("md", r"""
Two things show in these tables.

* **Symmetry.** Coded about θ = 180° (crank-end dead centre), the reactions along the stroke
  (Bx, Dx) are even functions of θ − 180° and those across it (By, Dy) odd ones, so half the
  terms of every model have a zero sum of squares (p = 1.0000). By and Dy average zero over a
  revolution, which makes their C.V. % (σ over the mean) meaningless. Model reduction drops the
  dead terms and leaves R² unchanged (below, without Design-Expert's hierarchy rule, which would
  keep A^2 and A^4 as parts of A^3 and A^5).
* **Adequacy.** Over the whole revolution R² falls to 0.97–0.999 and Dy's predicted R² to 0.90,
  against ≥ 0.994 on the paper's half revolution: a polynomial in θ is not periodic, and the
  reactions are sums of harmonics of the crank speed. Significant terms and an adequate
  precision ≫ 4 do not make an adequate model; the residuals of Dy show the misfit as a
  pattern, not noise.
"""),
("code", r"""
reduced = fits["Dy"].reduce(alpha=0.05, hierarchy=False)
print(reduced.term_names, f"R² {reduced.r2:.4f} (full {fits['Dy'].r2:.4f}), "
      f"pred R² {reduced.pred_r2:.4f} (full {fits['Dy'].pred_r2:.4f})")
"""),
("code", r"""
fits["Dy"].plot_diagnostics();
"""),
("md", r"""
## 3. What the paper's GA optimises

The paper's GA minimises the four fitted polynomials together over their one factor, so it
optimises the **crank angle θ**: it returns crank angles where no other angle has all four
(signed) reactions smaller. NSGA-II on the four surfaces of §1 (θ in 0–180°, the range they
were fitted on):
"""),
("code", r"""
seed_fits = {name: response_surface(half, getattr(slider_crank_reactions(np.radians(half)), name),
                                    degree=6, names=["A"]) for name in ("Bx", "By", "Dx", "Dy")}
problem = DesignProblem(
    variables=[Continuous("A", 0.0, 180.0)],
    objectives=[lambda v, f=f: f.predict(v["A"]) for f in seed_fits.values()],
    vectorized=True, objective_names=list(seed_fits))
pareto = minimize(problem, algorithm="nsga2", pop_size=40, n_gen=40, seed=0, progress=False)
angles = np.sort([x["A"] for x in pareto.pareto_set])
print(f"{len(angles)} non-dominated crank angles from {angles.min():.1f}° to {angles.max():.1f}°")

# the exact model on a 0.1° grid: which angles are non-dominated?
grid = np.arange(0.0, 180.01, 0.1)
exact = slider_crank_reactions(np.radians(grid))
F = np.column_stack([exact.Bx, exact.By, exact.Dx, exact.Dy])
dominated = [bool(np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1))) for f in F]
print(f"exact model: {len(grid) - sum(dominated)} of {len(grid)} grid angles are non-dominated")
for name, col in zip(("Bx", "By", "Dx", "Dy"), F.T):
    print(f"  min {name} = {col.min():8.1f} N at θ = {grid[col.argmin()]:5.1f}° ({grid[col.argmin()]:.0f}°)")
"""),
("md", r"""
**Finding.** Each reaction is least at a different angle (Bx at 0°, Dy at 41°, By at 111°, Dx
at 134°), so *every* crank angle between 0° and 180° is Pareto-optimal: the paper's GA cannot
return a decision, only a spread of θ. And θ is the operating state that the mechanism runs
through every revolution, not a design parameter; "minimising" a signed reaction picks its most
negative value, i.e. the largest load in the −x or −y direction. What a designer takes from the
revolution is the load case: the peak magnitudes, |B| = 6619.5 N and |D| = 3761.4 N, both at
head-end dead centre (θ = 0), where the piston and rod inertia forces peak.

## 4. A design question for the same mechanism

Which **crank radius r and rod length l** give the smallest peak crank-pin load for a stroke of
at least 177.8 mm (the paper's 2 × 3.5 in), with a rod at least 2.5 cranks long (rod
obliquity, piston side force)? A longer rod is heavier: its mass follows its length with the
paper's 2.495 kg / 0.254 m = 9.823 kg/m. The problem is the example config
`examples/slider_crank.toml` of `stiffkit optimize`:
"""),
("code", 'config_text = r"""\n' + EXAMPLE + '"""'),
("code", r"""
import dataclasses
from stiffkit.design import DesignConfig, optimize_design

cfg = DesignConfig.from_toml(config_text, source="examples/slider_crank.toml")
cfg = dataclasses.replace(cfg, optimizer=dataclasses.replace(cfg.optimizer, pop_size=30,
                                                             generations=40))
ga = optimize_design(cfg, seed=0)
print(ga.table())
plot_convergence(ga.result);
"""),
("md", r"""
Cross-check: a brute-force grid (r in 1 mm steps from the stroke's minimum, l in 2 mm steps),
then SLSQP started from the grid's best point.
"""),
("code", r"""
from scipy.optimize import minimize as scipy_minimize

def peak_B(r, l):
    return cfg.evaluate({"r": r, "l": l}, ["B_max"])["B_max"]

rs = np.arange(0.0889, 0.1201, 0.001)
ls = np.arange(0.150, 0.4501, 0.002)
best = min((peak_B(r, l), r, l) for r in rs for l in ls if l >= 2.5 * r)
print(f"grid:   r = {best[1]*1e3:.1f} mm, l = {best[2]*1e3:.1f} mm, peak |B| = {best[0]:.1f} N")
sol = scipy_minimize(lambda z: peak_B(*z) / 1e3, best[1:], method="SLSQP",
                     bounds=[(0.08, 0.12), (0.15, 0.45)],
                     constraints=[{"type": "ineq", "fun": lambda z: 2 * z[0] - 0.1778},
                                  {"type": "ineq", "fun": lambda z: z[1] - 2.5 * z[0]}])
r_opt, l_opt = sol.x
print(f"SLSQP:  r = {r_opt*1e3:.2f} mm, l = {l_opt*1e3:.2f} mm, peak |B| = {sol.fun*1e3:.1f} N")
x = ga.designs[0]
print(f"GA:     r = {x['r']*1e3:.2f} mm, l = {x['l']*1e3:.2f} mm, peak |B| = {ga.values[0]['B_max']:.1f} N "
      f"({(ga.values[0]['B_max'] / (sol.fun * 1e3) - 1) * 100:+.2f} % against SLSQP)")
paper_B = peak_B(0.0889, 0.254)
print(f"paper's mechanism (r = 88.9 mm, l = 254 mm, rod mass ∝ l): {paper_B:.1f} N; the optimum "
      f"(l = {l_opt * 1e3:.0f} mm, {sol.fun * 1e3:.0f} N) is {(1 - sol.fun * 1e3 / paper_B) * 100:.1f} % below it")
"""),
("md", r"""
**Answer.** The smallest crank that gives the stroke (r = 88.9 mm) and the shortest rod the
l/r ≥ 2.5 rule allows (l = 222 mm): peak |B| = 6455 N, 2.5 % below the paper's 254 mm rod (with
the rod's mass scaled to its length). Both constraints are active, so the optimum is a vertex
of the feasible region: SLSQP finds it exactly, the grid to its 2 mm step, and the GA comes
within a fraction of a per cent (printed above). The crank-pin load falls with a shorter rod
because the lighter rod's inertia outweighs the larger obliquity term $r/l$ of the piston
acceleration $r\omega^2(\cos\theta + (r/l)\cos 2\theta)$.

The piston pin wants the opposite: its load is mostly piston inertia, which falls as l grows.
NSGA-II on both peaks gives the trade-off a designer picks from:
"""),
("code", r"""
text = config_text.replace(
    "[optimizer]", '[[objectives]]\nquantity = "D_max"\n[optimizer]').replace(
    'algorithm = "ga"', 'algorithm = "nsga2"')
two = DesignConfig.from_toml(text)
two = dataclasses.replace(two, optimizer=dataclasses.replace(two.optimizer, pop_size=30,
                                                             generations=40))
front = optimize_design(two, seed=0)
fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
plot_pareto(front.result, ax=ax[0])
ax[1].plot([x["l"] * 1e3 for x in front.designs], [v["B_max"] for v in front.values], "o", label="peak |B|")
ax[1].plot([x["l"] * 1e3 for x in front.designs], [v["D_max"] for v in front.values], "s", label="peak |D|")
ax[1].set_xlabel("rod length l [mm]"); ax[1].set_ylabel("peak pin load [N]"); ax[1].legend(); ax[1].grid(True)
r_front = np.array([x["r"] for x in front.designs])
B_front = np.array([v["B_max"] for v in front.values]); D_front = np.array([v["D_max"] for v in front.values])
print(f"{len(front.designs)} Pareto designs; r from {r_front.min()*1e3:.2f} to {r_front.max()*1e3:.2f} mm "
      "(all at the stroke's minimum): the front is a sweep of the rod length")
print(f"peak |B| from {B_front.min():.0f} to {B_front.max():.0f} N while peak |D| goes from "
      f"{D_front[B_front.argmin()]:.0f} to {D_front[B_front.argmax()]:.0f} N: "
      f"{np.ptp(B_front) / np.ptp(D_front):.1f} N of |B| per N of |D|")
"""),
("md", r"""
Along the front every design keeps the smallest crank; lengthening the rod trades crank-pin load
for piston-pin load at about 2.9 N of |B| per N of |D|. If the drive is
what is sized instead, the peak crank torque has an interior optimum (a smooth problem that the
response-surface route reproduces, see `tests/test_design_config.py`):
"""),
("code", r"""
ls = np.arange(0.20, 0.401, 0.0025)
torque = [cfg.evaluate({"r": 0.0889, "l": l}, ["torque_max"])["torque_max"] for l in ls]
i = int(np.argmin(torque))
print(f"least peak drive torque {torque[i]:.1f} N·m at l = {ls[i]*1e3:.1f} mm (l/r = {ls[i]/0.0889:.2f}); "
      f"{torque[0]:.1f} N·m at 200 mm, {torque[-1]:.1f} N·m at 400 mm")
"""),
]
