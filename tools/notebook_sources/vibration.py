CELLS = [
("md", r"""
# Vibration: natural frequencies, the tool-point FRF and mode shapes

The stiffness model of a robot plus its inertia gives its low natural frequencies — what limits
feed rates in robotic milling (chatter), settling after fast moves, and the breakthrough surge in
drilling. `stiffkit.modal(robot, q)` solves $K\varphi = \omega^2 M \varphi$ with the **same**
stiffness as `stiffkit.cartesian_stiffness` (methods `joints`, `vjm`, `msa`) and Pinocchio's mass
matrix of the URDF inertias (`mass="urdf"`) or of the beams' own mass (`mass="beams"`).

The UR5 spec bundled with stiffkit holds **estimated** joint springs and aluminium tubes, and the
FANUC R-2000iC's masses are unchecked values from the data's source repository: the numbers below
illustrate the method, not a particular arm.
"""),
("code", r"""
import numpy as np
import matplotlib.pyplot as plt
import stiffkit
from stiffkit.maps import SobolSampler, plot_positions
from stiffkit.modal import first_frequency_map, mode_overlay

ur5 = stiffkit.load_robot("ur5")
fanuc = stiffkit.load_robot("fanuc_r2000ic")
q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.4])
for method, mass in [("joints", "urdf"), ("vjm", "urdf"), ("vjm", "beams"), ("msa", "beams")]:
    r = stiffkit.modal(ur5, q, method=method, mass=mass)
    print(f"{method:6s} mass={mass:5s}  " + "  ".join(f"{f:7.2f}" for f in r.frequencies[:6]), "Hz")
"""),
("md", r"""
With rigid links (`joints`) the six modes are those of the joint springs; the link beams of `vjm`
lower them and add beam modes. `vjm` (a Pinocchio model with a virtual joint for every beam
direction) and `msa` (a frame structure with nodal and element masses) are the same model solved
by two codes: their frequencies agree to round-off. Every mode is normalised to unit modal mass,
and the modes together (plus the static residual of massless beam pieces) give back the static
compliance of the method:
"""),
("code", r"""
a = stiffkit.modal(ur5, q, method="vjm", mass="beams")
b = stiffkit.modal(ur5, q, method="msa", mass="beams")
gap = np.max(np.abs(a.frequencies / b.frequencies - 1))
print(f"vjm vs msa, {a.n_modes} modes: largest relative difference {gap:.1e}")
assert gap < 1e-8
t = a.tool_shapes / a.angular_frequencies
C = stiffkit.cartesian_stiffness(ur5, q, method="vjm").compliance
err = np.abs(t @ t.T + a.residual_compliance - C).max() / np.abs(C).max()
print(f"sum over modes + residual vs the static compliance: {err:.1e}")
assert err < 1e-10
print(a.table(4))
"""),
("md", r"""
The table lists each mode's **effective mass at the tool** per direction, $1/(J\varphi_r)_d^2$:
the mass of the one-DoF oscillator the mode is at the tool point (its stiffness is $\omega_r^2$
times it). Small numbers mark the directions a mode shakes the tool in.

## Frequencies across the workspace

`first_frequency_map` computes the first natural frequency at many configurations in one batched
call (Pinocchio's `crba` per sample, the eigenproblems stacked), and the lowest frequency whose mode
moves the tool along each world axis (`first_frequency_x`, ...). The same indices come out of the
stiffness maps' kernel, so they can be plotted like the stiffness indices:
"""),
("code", r"""
ds = first_frequency_map(ur5, SobolSampler(4096, seed=1))
f1 = ds.first_frequency.values
print(f"UR5 first natural frequency over {f1.size} configurations: {f1.min():.1f} to "
      f"{f1.max():.1f} Hz (median {np.median(f1):.1f} Hz)")
assert f1.max() / f1.min() > 1.2          # it changes by tens of percent across the workspace
single = stiffkit.modal(ur5, ds.q.values[100]).first_frequency
assert abs(single - f1[100]) < 1e-9 * single
fig = plt.figure(figsize=(11, 4.2), layout="constrained")
ax = fig.add_subplot(1, 2, 1)
bins = np.linspace(f1.min(), np.percentile(ds.first_frequency_z.values, 99), 50)
ax.hist(f1, bins=bins, histtype="step", lw=2, color="tab:blue", label="first_frequency")
ax.hist(ds.first_frequency_z.values, bins=bins, histtype="step", lw=2, color="tab:orange",
        label="first_frequency_z (lowest moving the tool along z)")
ax.set_xlabel("frequency [Hz]"); ax.set_ylabel("samples"); ax.legend(fontsize=8)
plot_positions(ds, "first_frequency", ax=fig.add_subplot(1, 2, 2, projection="3d"), log=False)
plt.show()
"""),
("md", r"""
The FANUC R-2000iC (joint springs only, as published) with a 50 kg spindle at its tool, over the
shoulder and elbow angles (the other joints at zero): the first frequency drops as the arm
stretches out and its inertia about the base grows.
"""),
("code", r"""
j2 = np.radians(np.linspace(-40, 60, 41))
j3 = np.radians(np.linspace(-60, 40, 41))
G2, G3 = np.meshgrid(j2, j3, indexing="ij")
qs = np.zeros((G2.size, 6)); qs[:, 1] = G2.ravel(); qs[:, 2] = G3.ravel()
fm = first_frequency_map(fanuc, qs, payload=50.0)
F = fm.first_frequency.values.reshape(G2.shape)
print(f"FANUC with 50 kg: first frequency {F.min():.2f} to {F.max():.2f} Hz over the grid")
assert F.max() / F.min() > 1.2
plt.figure(figsize=(5.6, 4.2))
plt.pcolormesh(np.degrees(j3), np.degrees(j2), F, shading="auto", cmap="viridis")
plt.colorbar(label="first natural frequency [Hz]")
plt.xlabel("J3 [deg]"); plt.ylabel("J2 [deg]"); plt.title("FANUC R-2000iC, 50 kg payload")
plt.show()
"""),
("md", r"""
## The tool-point frequency response

From the modes, the receptance $H(\omega) = \sum_r \frac{t_r t_r^T}{\omega_r^2 - \omega^2 + 2i\zeta_r
\omega_r \omega} + R$ at the tool [m/N], with a modal damping ratio (here an assumed 5 % for every
mode; the spec's `[damping]` table or Rayleigh coefficients work too). At $\omega = 0$ it is the
static compliance; machining engineers read its inverse, the dynamic stiffness $1/|H|$:
"""),
("code", r"""
qf = np.radians([0.0, 20.0, -10.0, 0.0, 30.0, 0.0])
rf = stiffkit.modal(fanuc, qf, payload=50.0, damping=0.05)
H = rf.frequency_response(fmin=1, fmax=200, n=600)
static = stiffkit.cartesian_stiffness(fanuc, qf).compliance
assert np.allclose(rf.frequency_response([0.0]).receptance[0].real, static, rtol=1e-10,
                   atol=1e-12 * np.abs(static).max())
for c in "xyz":
    k, f = H.min_dynamic_stiffness(c)
    print(f"{c}: static stiffness {1 / static['xyz'.index(c), 'xyz'.index(c)]:.3g} N/m, smallest "
          f"dynamic stiffness {k:.3g} N/m at {f:.1f} Hz")
H.plot(("x", "y", "z"))
plt.show()
"""),
("md", r"""
## Mode shapes

`stiffkit.modal.show_mode` draws a mode over the robot in meshcat: the ghost swings between $\pm a$
times the mode shape (scaled so that it moves 8 % of the robot's reach), the frequency in the
legend and by the tool; the animation is part of the scene, so the static page keeps it (meshcat's
controls play it). The FANUC's first mode:
"""),
("code", r"""
from stiffkit.modal import show_mode
from stiffkit.viz import Viewer

viewer = Viewer(fanuc, server=False)
show_mode(viewer, rf, 0)
viewer.render_static(height=420)
"""),
("md", r"""
The same ghosts, drawn here as stick figures: the UR5's first two modes with its beams carrying
their own mass (`vjm`, bent centre lines) — the robot in grey, the ghost at $+a$ and $-a$ in colour.
"""),
("code", r"""
def sticks(ax, g, **kw):
    p = g.joint_placements[:, :3, 3]
    ax.plot(*np.vstack([p, g.frame_placement[:3, 3]]).T, "-o", ms=3, **kw)
    for line in g.centre_lines:
        ax.plot(*line.points.T, lw=3, alpha=0.6, color=kw.get("color"))

res = stiffkit.modal(ur5, q, method="vjm", mass="beams")
fig = plt.figure(figsize=(11, 4.6), layout="constrained")
for k in (0, 1):
    ax = fig.add_subplot(1, 2, k + 1, projection="3d")
    base = mode_overlay(ur5, res, k, amplitude=1e-9)
    sticks(ax, base, color="0.5")
    for sign, color in ((1, "tab:red"), (-1, "tab:blue")):
        sticks(ax, mode_overlay(ur5, res, k, sign=sign), color=color)
    ax.set_title(f"mode {k + 1}: {res.frequencies[k]:.1f} Hz (tool moves mostly along "
                 f"{res.dominant_directions()[k]})", fontsize=9)
    ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]"); ax.set_zlabel("z [m]")
plt.show()
"""),
]
