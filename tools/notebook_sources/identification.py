CELLS = [
("md", r"""
# Joint stiffness identification: the FANUC R-2000iC measurements

43 real measurements of a FANUC R-2000iC (Liu, Feng, Gu, Liu, Li, Jin, SJTU; public repository
`longton2001-pixel/breakthrough-surge-suppression-in-high-speed-robotic-drilling`, see
`urdf/fanuc_r2000ic.README.md`): at each pose a known force $f$ [N] pulls on the tool and the
tool's displacement $\delta p$ [m] is measured, both in base (world) axes. stiffkit bundles the
robot (`fanuc_r2000ic`: modified-DH kinematics, the published joint stiffness, tip frame `tool`)
and the data.

With joint springs only, $\delta x_s = J_s\,\mathrm{diag}(c)\,J_s^T w_s$ is linear in the joint
compliances $c_i = 1/k_i$, so identification is linear least squares:
$A_s[:, i] = J_{s,i}\,(J_{s,i}^T w_s)$ and $\delta p_s = A_s c$.
"""),
("code", r"""
import numpy as np
import stiffkit
from stiffkit.identification import (identify_joint_stiffness, observation_matrix,
                                     plan_experiment, read_measurements)

robot = stiffkit.load_robot("fanuc_r2000ic")
path = stiffkit.sources.bundled_dir() / "fanuc_r2000ic.measurements.csv"
meas = read_measurements(path, robot)
published = robot.joint_stiffness
print(robot)
print(len(meas), "samples; joints", ", ".join(meas.joint_names))
forces = np.linalg.norm(meas.wrench[:, :3], axis=1)
tool = robot.model.frames[robot.frame_id("tool")].placement.translation
print(f"applied forces {forces.min():.0f} to {forces.max():.0f} N; tool offset from the flange "
      f"{np.linalg.norm(tool):.1f} m")
"""),
("md", r"""
## How well do the published values predict the data?

The source publishes the joint stiffness and the measurements, not a prediction error. This
project's own reproduction (stated in `urdf/fanuc_r2000ic.README.md`): with the published
stiffness, joints only and rigid links, the predicted translational deflections miss the
measured ones by 0.371 mm on average, mean measured deflection 1.587 mm. "On average" is the
mean over samples of the Euclidean norm of (predicted − measured):
"""),
("code", r"""
pred = np.array([stiffkit.deflection(robot, q, w).translation
                 for q, w in zip(meas.q, meas.wrench)])
err = np.linalg.norm(pred - meas.displacement, axis=1)
measured = np.linalg.norm(meas.displacement, axis=1).mean()
print(f"mean error {err.mean() * 1e3:.4f} mm = {err.mean() * 1e3:.3f} mm (RMS "
      f"{np.sqrt(np.mean(err**2)) * 1e3:.4f} mm), mean measured deflection "
      f"{measured * 1e3:.4f} mm = {measured * 1e3:.3f} mm")
"""),
("md", r"""
## Fit the six joint compliances

A plain fit, and a robust one (samples whose residual exceeds $\chi^2_3(0.999)\,\hat\sigma^2$
with $\hat\sigma = 1.4826\,\mathrm{median}|r|$ are dropped, and the fit repeated).
"""),
("code", r"""
from stiffkit.identification.fit import _MAD_TO_SIGMA, ROBUST_QUANTILE

print(f"robust fit: quantile {ROBUST_QUANTILE}, sigma = {_MAD_TO_SIGMA} median|r|")
plain = identify_joint_stiffness(robot, meas)
robust = identify_joint_stiffness(robot, meas, robust=True)
print(plain.table(), "\n")
print(robust.table(), "\n")
print(f"{'joint':<6}{'published':>12}{'plain fit':>12}{'ratio':>8}{'robust fit':>12}{'ratio':>8}"
      "   [N·m/rad]")
for j, name in enumerate(robot.joint_names):
    print(f"{name:<6}{published[j]:>12.4g}{plain.stiffness[j]:>12.4g}"
          f"{plain.stiffness[j] / published[j]:>8.2f}{robust.stiffness[j]:>12.4g}"
          f"{robust.stiffness[j] / published[j]:>8.2f}   plain fit {(plain.stiffness[j] / published[j] - 1) * 100:+.0f} %")
"""),
("md", r"""
**Reading the numbers.** The fit does not give back the published values; J2 and J6 differ most
(J2 −34 %, J6 +159 % in the plain fit), and the published J2 and J6 lie outside
this fit's 95 % intervals. Both are plausible consequences of the data and the model rather
than of one of the two fits being wrong:

* **J6** is the least excited joint: pure forces through a 0.4 m tool offset twist the flange
  little, so its compliance has a relative standard error of 48 % and its interval
  reaches to very stiff values.
* **J2 and J3** are parallel horizontal axes; their estimates correlate strongly (below). The
  R-2000iC drives J3 through a parallelogram (model angle $q_3 = -(\theta_2 + \theta_3)$), so a
  diagonal compliance of the motors is *not* diagonal in the model coordinates, and link
  bending, absent from a joints-only model, loads the long-lever joints J2 and J3 most.
* The residual (0.3 mm mean error on 1.6 mm) is well above typical laser-tracker repeatability (tens of
  µm): much of it is model error, so the intervals, which assume independent noise, are
  optimistic.
"""),
("code", r"""
C = plain.compliance_covariance
s = np.sqrt(np.diag(C))
print("correlation of the compliance estimates:")
print(np.array2string(C / np.outer(s, s), precision=2, suppress_small=True))
print("relative standard error of c:", np.round(plain.compliance_std_error / plain.compliance, 3),
      f"(J6: {plain.compliance_std_error[5] / plain.compliance[5]:.0%})")
print(f"plain fit: mean error {plain.mean_error * 1e3:.1f} mm on a mean measured deflection of "
      f"{measured * 1e3:.1f} mm")
"""),
("md", r"""
## Designing the next experiment

`plan_experiment` picks poses (uniform within the joint limits) and loads (±1000 N along world
x, y, z) that make the fit well conditioned. With the noise level of the real fit
($\hat\sigma$ per component) we can compare the expected relative standard errors of 12
designed measurements with those of the 43 measured ones (the designed loads are 1000 N, the
measured ones 115–1166 N, so part of the gain is the load; ±F at one pose is a push and a pull,
the same information twice).
"""),
("code", r"""
plan = plan_experiment(robot, candidates=300, choose=12, loads=1000.0, criterion="D", seed=0)
print(plan.table())
from stiffkit.identification import Measurements

planned = Measurements(robot.joint_names, plan.q, plan.wrench, np.zeros((len(plan), 3)))
A = observation_matrix(robot, planned).matrix.reshape(-1, 6)
se = plain.sigma * np.sqrt(np.diag(np.linalg.inv(A.T @ A)))
print("\nexpected relative std error, 12 designed:", np.round(se / plain.compliance, 3))
print("relative std error, 43 measured:        ",
      np.round(plain.compliance_std_error / plain.compliance, 3))
print("\nCSV template (first lines):")
print("\n".join(plan.csv_template().splitlines()[:3]))
"""),
("md", r"""
## How well does the fit predict poses it has not seen? Leave-one-out

The residual above is in-sample: every sample helped fit the compliances it is compared with.
Leave-one-out refits the six compliances 43 times, each time without one sample, and predicts
that sample. Its **out-of-sample error** is what a user of the identified model should expect
at a new pose, and the **coverage** says whether the nominal 95 % prediction intervals (the
compliances' uncertainty plus the measurement noise the fit estimates, Student t with the fit's
degrees of freedom) are honest on held-out data. `stiffkit identify ... --cv loo --json` gives
the same numbers under the key `cv`.
"""),
("code", r"""
from stiffkit.identification.crossval import cross_validate

cv = cross_validate(robot, meas)              # folds="loo"; folds=5 for 5-fold
print(cv.table())
print(f"in-sample mean error {plain.mean_error * 1e3:.4f} mm; out-of-sample mean "
      f"{cv.mean_error * 1e3:.4f} mm, median {cv.median_error * 1e3:.4f} mm, "
      f"max {cv.max_error * 1e3:.4f} mm; coverage {100 * cv.coverage:.1f} %")
loo_mean_mm, loo_cov = round(cv.mean_error * 1e3, 3), round(100 * cv.coverage, 1)
assert (loo_mean_mm, loo_cov) == (0.331, 93.8)
assert round(plain.mean_error * 1e3, 3) == 0.309 and cv.mean_error > plain.mean_error
assert len(meas) * 3 == 129 and round(plain.sigma * 1e3, 2) == 0.22
assert [cv.labels[i] for i in np.argsort(-cv.errors)[:3]] == ["16", "10", "23"]
"""),
("md", r"""
**Reading the numbers.** Out of sample the model misses by 0.331 mm on average, a little more
than in-sample (0.309 mm): with 129 equations for 6 unknowns the fit barely over-fits. The 95 %
prediction intervals hold 93.8 % of the held-out components, close to nominal: the noise the
fit estimates ($\hat\sigma$ ≈ 0.22 mm per component) absorbs the model error (link bending,
the parallelogram) as if it were noise, so the *prediction* intervals are about right on poses
like the measured ones. The three samples with the largest errors (16, 10, 23) come back below
as the most influential.

## Residual diagnostics

Residuals against the predicted deflection and against the load each joint carries; leverage
and Cook's distance (how far the estimate moves when a whole sample is deleted); the
Breusch–Pagan test (Koenker's form) for noise that grows with the deflection.
"""),
("code", r"""
from stiffkit.identification.diagnostics import residual_diagnostics

diag = residual_diagnostics(robot, meas)
print(diag.table())
fig = diag.plot()
assert diag.most_influential == ("23", "10", "16") and not diag.influential
assert round(diag.bp_pvalue, 3) == 0.044 and diag.noise_grows
assert round(diag.sample_cooks_distance.max(), 2) == 0.52 and round(diag.cooks_threshold, 2) == 0.90
assert plain.dof == 123
"""),
("md", r"""
No sample is influential by Cook's rule (the largest, sample 23, has $D = 0.52$ below the
median of $F(6, 123)$, 0.90). The Breusch–Pagan p-value, 0.044, is just below 0.05: weak
evidence that the scatter grows with the deflection, so the weighted fit is offered — noise
variance $a + b\,\|\widehat{\delta p}\|^2$ fitted to the residuals, then weights
$1/(a + b\,\|\widehat{\delta p}_s\|^2)$ (`weights="deflection"`, `stiffkit identify --weighted`).
It changes the stiffness by less than its standard errors and does not predict held-out samples
better here:
"""),
("code", r"""
weighted = diag.weighted
cv_w = cross_validate(robot, meas, weights="deflection")
print(f"{'joint':<6}{'plain':>12}{'weighted':>12}{'change / std error':>20}")
for j, name in enumerate(robot.joint_names):
    change = (weighted.stiffness[j] - plain.stiffness[j]) / plain.stiffness_std_error[j]
    print(f"{name:<6}{plain.stiffness[j]:>12.4g}{weighted.stiffness[j]:>12.4g}{change:>20.2f}")
    assert abs(change) < 1
print(f"leave-one-out: plain {cv.mean_error * 1e3:.4f} mm, weighted {cv_w.mean_error * 1e3:.4f} mm"
      f" (coverage {100 * cv_w.coverage:.1f} %)")
assert cv_w.mean_error > cv.mean_error
"""),
("md", r"""
## The identified spec carries its covariance; predictions carry their band

`stiffkit identify ... -o SPEC.toml` (or `identified_spec_toml`) writes the covariance of the
identified compliances, the noise and the degrees of freedom into an `[uncertainty]` section;
`load_robot` reads it and `deflection(..., uncertainty=True)` returns the covariance of the
displacement with confidence intervals (where is the true deflection?) and prediction intervals
(where will a new measurement fall?), level stated. The deflection is linear in the
compliances, so the delta method is exact; Monte Carlo (seeded, 100,000 draws) agrees.
"""),
("code", r"""
from stiffkit.identification import identified_spec_toml
from stiffkit.uncertainty import identified_robot, propagate_function

text = identified_spec_toml(robot, plain, source="fanuc_r2000ic.measurements.csv")
print("\n".join(text.splitlines()[-14:-4]))
ident = identified_robot(robot, plain)          # the same spec, parsed back
q0, w0 = meas.q[0], np.array([0.0, 0.0, -1000.0, 0.0, 0.0, 0.0])
d = stiffkit.deflection(ident, q0, w0, uncertainty=True)
print(d.summary())
params = ident.spec.uncertainty
S = d.propagation.sensitivity                     # ∂δx/∂c (6, 6)
nominal = 1.0 / ident.joint_stiffness
mc = propagate_function(lambda c: (c - nominal) @ S.T + d.displacement, nominal,
                        params.covariance, method="monte carlo", samples=100_000, seed=1,
                        vectorised=True, positive=np.zeros(6, bool))
print("std [mm], delta method:", np.round(d.displacement_std[:3] * 1e3, 4),
      " Monte Carlo:", np.round(mc.std[:3] * 1e3, 4))
assert np.all(np.abs(mc.covariance - d.displacement_covariance) <= 4 * mc.covariance_error + 1e-30)
"""),
("md", r"""
The magnitude $\|\delta p\|$ is not linear in the compliances: Monte Carlo gives its band (the
draws through the exact linear map), the first-order delta method its check.
"""),
("code", r"""
def magnitude(c):
    return np.linalg.norm(((c - nominal) @ S.T + d.displacement)[:, :3], axis=1)[:, None]

mag = propagate_function(magnitude, nominal, params.covariance, method="monte carlo",
                         samples=100_000, seed=2, vectorised=True, positive=np.zeros(6, bool))
from stiffkit.uncertainty import quantile
z = quantile(0.95, params.dof)
print(f"|δp| = {mag.value[0] * 1e3:.3f} ± {z * mag.std[0] * 1e3:.3f} mm (95 %, {mag.describe()}; "
      f"delta method ± {z * np.sqrt(mag.delta_covariance[0, 0]) * 1e3:.3f} mm)")
"""),
("md", r"""
Loaded mode (the nonlinear equilibrium under the dead load) is not linear in the compliances:
it is sampled, one solve per draw, with the delta method as the check.
"""),
("code", r"""
dl = stiffkit.deflection(ident, q0, w0, method="vjm", loaded=True,
                         uncertainty=dict(samples=200, seed=3))
print(dl.propagation.describe())
print("std [mm], Monte Carlo:", np.round(dl.displacement_std[:3] * 1e3, 4),
      " delta check:", np.round(np.sqrt(np.diag(dl.propagation.delta_covariance)[:3]) * 1e3, 4))
lin = propagate_function(lambda c: (c - nominal) @ S.T + d.displacement, nominal,
                         params.covariance, method="monte carlo", samples=200, seed=3,
                         vectorised=True)     # the same 200 draws, through the linear model
gap = float(np.max(np.abs(dl.displacement_std[:3] / lin.std[:3] - 1)))
print("the same draws, linear model:", np.round(lin.std[:3] * 1e3, 4),
      f"(largest difference {100 * gap:.2f} %)")
assert gap < 0.02
assert round(100 * plain.compliance_std_error[5] / plain.compliance[5]) == 48
"""),
("md", r"""
With 200 draws a Monte Carlo standard deviation carries about 5 % sampling error
($1/\sqrt{2N}$), which is the gap to the delta check; the same draws pushed through the linear
model give the loaded-mode standard deviations to within 2 %: at 1 kN the nonlinearity of the
equilibrium does not matter for the band. (Draws with a non-positive compliance — J6's standard
error is 48 % of its value — are redrawn, as no spring is negative.)
"""),
("md", r"""
## The band across the workspace

`stiffness_map(..., uncertainty=True)` adds the standard deviation of the deflection (exact) and
of $k_{min}$ (first order) to every sample.
"""),
("code", r"""
from stiffkit.maps import SobolSampler, stiffness_map

ds = stiffness_map(ident, SobolSampler(2048, seed=1), wrench=w0, uncertainty=True,
                   progress=False)
rel_k = ds.k_min_std.values / ds.k_min.values
dz = ds.deflection_std.values[:, 2] / np.abs(ds.deflection.values[:, 2])
print(f"std of k_min / k_min: median {100 * np.median(rel_k):.1f} %, 95th percentile "
      f"{100 * np.percentile(rel_k, 95):.1f} %")
print(f"std of δz / |δz| under 1 kN down: median {100 * np.median(dz):.1f} %")
import matplotlib.pyplot as plt
fig, ax = plt.subplots(figsize=(5, 3.2))
ax.hist(100 * rel_k, bins=40)
ax.set_xlabel("std of k_min / k_min [%]")
ax.set_ylabel("samples")
ax.set_title("FANUC R-2000iC, identified joints, 2048 Sobol poses")
fig.tight_layout()
"""),
("md", r"""
## Designing the next experiment for prediction

D-optimal plans shrink the compliances' confidence ellipsoid; I-optimal plans shrink the band
where the robot will work. With the current fit as prior, both plans of 12 measurements are
compared at a region of interest (here: 10 poses around the first measured ones), under the
plan's ±1000 N loads:
"""),
("code", r"""
from stiffkit.identification.ioptimal import compare_plans

rng = np.random.default_rng(3)
region = meas.q[:10] + rng.normal(0.0, 0.05, (10, 6))
comparison = compare_plans(robot, region=region, prior=plain, candidates=200, choose=12,
                           loads=1000.0, seed=0)
print(comparison.table())
assert comparison.rms("I") <= comparison.rms("D") < comparison.rms("prior")
"""),
("md", r"""
## Postures and paths: optimise the bound, see the band

The task-space tools take the identified spec as well: `deflection_ucb` (or
`ConfidenceBound(objective)`) minimises the one-sided 95 % upper confidence bound of the
deflection over the free rotation about the drill axis instead of its mean, and `path_band`
gives the band along a planned path (Monte Carlo through the exact linear map, the delta
method as its check).
"""),
("code", r"""
from stiffkit.task import Deflection as DeflectionObjective, PathData, optimize_posture, plan_path, pose_of
from stiffkit.uncertainty.task import ConfidenceBound, path_band

taught = np.radians([10, 20, -10, 30, -40, 20])
load = np.array([200.0, 100.0, -400.0, 0.0, 0.0, 0.0])
target = pose_of(ident, taught)
mean_best = optimize_posture(ident, target, free_axis="z", objective=DeflectionObjective(load),
                             reference=taught)
ucb_best = optimize_posture(ident, target, free_axis="z",
                            objective=ConfidenceBound(DeflectionObjective(load)), reference=taught)
print(f"mean-optimal: |δp| {mean_best.value * 1e3:.4f} mm at φ = {np.degrees(mean_best.free_angle):.1f}°; "
      f"bound-optimal: 95 % bound {ucb_best.value * 1e3:.4f} mm at φ = {np.degrees(ucb_best.free_angle):.1f}°")
n = 15
T0 = target
line = PathData(T0[:3, 3] + np.linspace(0, 1, n)[:, None] * np.array([0.0, 0.3, 0.0]),
                np.tile(T0[:3, 2], (n, 1)), None, np.tile(load, (n, 1)))
path = plan_path(ident, line, objective="deflection_ucb")
band = path_band(ident, path, samples=4000, seed=0)
print(f"band of |δp| along the path: ±{1e3 * np.mean(np.diff(band.magnitude_interval, axis=1)) / 2:.3f} mm "
      f"(Monte Carlo std {1e3 * band.magnitude_std.mean():.4f} mm, delta method {1e3 * band.magnitude_delta_std.mean():.4f} mm)")
ax = band.plot()
"""),
]
