CELLS = [
("md", r"""
# Machining postures on the FANUC R-2000iC: drilling, milling, compensation, task-space maps

A robot that drills or mills holds a spindle: the rotation about the tool axis is free. That
free angle, together with the IK branch, changes how much the robot bends along the feed by
tens of percent. `stiffkit.task` finds the best posture for a task in one call, plans a path
with a bounded joint step, predicts the tool deflection along it, computes the commanded
poses that cancel it (offline compensation), and maps stiffness over a plane of tool positions.

The robot is the bundled FANUC R-2000iC with the joint stiffness published by Liu et al. (SJTU,
see `urdf/fanuc_r2000ic.README.md`): joint springs only, rigid links, method `joints`. Its
frame `tool` has its z axis along the drill.
"""),
("code", r"""
import math
import numpy as np
import matplotlib.pyplot as plt
import stiffkit
from stiffkit.task import (Compliance, Deflection, EffectiveMass, PathData, TaskGrid,
                           compensate, optimize_posture, plan_path, pose_of, solve_ik, task_map)
from stiffkit.task.plots import plot_task_map

robot = stiffkit.load_robot("fanuc_r2000ic")
taught = np.radians([10.0, 20.0, -10.0, 30.0, -40.0, 20.0])   # the taught drilling posture
target = pose_of(robot, taught)                                # 4x4, tool → base [m]
axis = target[:3, 2]                                           # the drill axis (world)
print(robot)
print("drill point [m]:", target[:3, 3].round(4), " drill axis:", axis.round(4))
"""),
("md", r"""
## Every IK solution of the pose

`solve_ik` finds all branches numerically (damped Newton from random starts, deduplicated modulo
2π), keeps those within the joint limits and labels them by shoulder, elbow and wrist. Each
solution reproduces the pose to round-off (the residual columns):
"""),
("code", r"""
full = solve_ik(robot, target)
print(full.table())
five = solve_ik(robot, target, free_axis="z")   # the drill axis only: one solution per branch
print()
print(five.table())
assert max(s.position_error for s in full) < 1e-9 and max(s.rotation_error for s in full) < 1e-9
"""),
("md", r"""
## The stiffest drilling posture

The thrust acts along the drill axis $n$, so the objective is the compliance along it,
$n^T C_{tt} n$ [m/N]. `optimize_posture` scans the free angle on every branch, refines the
minima along their branch and compares with the taught posture:
"""),
("code", r"""
best = optimize_posture(robot, target, free_axis="z", objective=Compliance("axis"),
                        reference=taught)
print(best.summary())
thrust = 500.0   # N, a drilling thrust along the axis
gain_um = thrust * (best.reference_value - best.value) * 1e6
print(f"under {thrust:.0f} N of thrust the drill point yields {thrust * best.value * 1e3:.4f} mm "
      f"instead of {thrust * best.reference_value * 1e3:.4f} mm ({gain_um:.1f} µm less)")
assert best.improvement > 0
best.plot()
plt.show()
"""),
("md", r"""
## Breakthrough: compliance over effective mass

When the drill breaks through, the thrust vanishes and the elastic energy $F^2 c / 2$ stored
along the axis turns into motion of the tool's effective mass $m$ along it: the surge speed is
$F\sqrt{c/m}$. The effective mass a point force along $n$ meets is
$m = 1/(n^T (J M^{-1} J^T)_{tt}\, n)$ with Pinocchio's mass matrix $M$. The ratio $c/m$ is one
objective:
"""),
("code", r"""
surge = optimize_posture(robot, target, free_axis="z",
                         objective=Compliance("axis") / EffectiveMass("axis"), reference=taught)
print(surge.summary())
v_best = thrust * math.sqrt(surge.value)
v_taught = thrust * math.sqrt(surge.reference_value)
print(f"surge speed at {thrust:.0f} N: {v_best * 1e3:.1f} mm/s instead of {v_taught * 1e3:.1f} mm/s")
assert surge.value < surge.reference_value
"""),
("md", r"""
## A milling pass

A 0.3 m pass along the base y axis with a cutting force of (150, 80, −300) N at the tool, 200
waypoints. `plan_path` chooses the free angle and branch per waypoint by dynamic programming:
the summed deflection $\|(C w)_t\|$ is minimised while no joint moves more than 2° between
waypoints. The reference is the taught orientation (free angle 0) followed along the path.
"""),
("code", r"""
n = 200
s = np.linspace(0.0, 1.0, n)[:, None]
pos = target[:3, 3] + s * np.array([0.0, 0.3, 0.0])
wrench = np.array([150.0, 80.0, -300.0, 0.0, 0.0, 0.0])
data = PathData(pos, np.tile(axis, (n, 1)), None, np.tile(wrench, (n, 1)))
path = plan_path(robot, data, objective="deflection", max_joint_step=math.radians(2.0))
print(path.table(every=40))
chosen = np.linalg.norm(path.deflection[:, :3], axis=1)
ref = np.linalg.norm(path.reference_deflection[:, :3], axis=1)
print(f"mean deflection {chosen.mean() * 1e3:.4f} mm (reference {ref.mean() * 1e3:.4f} mm), "
      f"largest joint step {math.degrees(path.joint_step.max()):.3f}°, "
      f"{len(path.switches)} branch switch(es)")
assert path.joint_step.max() <= math.radians(2.0) + 1e-12
assert chosen.sum() <= ref.sum()
path.plot()
plt.show()
"""),
("md", r"""
## Offline compensation

The commanded joints that put the *deflected* tool on the nominal path: the target is shifted
against the predicted deflection and the IK solved again until the deflected tool lands on the
path. The residual is the predicted pose error that remains:
"""),
("code", r"""
comp = compensate(robot, path.q, path.wrench)
print(f"{comp.iterations} iterations: largest deflection {comp.deflection_position.max() * 1e3:.4f}"
      f" mm, largest residual {comp.residual_position.max() * 1e3:.3g} mm, "
      f"{100 * comp.ratio:.2g} % of the deflection")
assert comp.ratio < 0.01   # the issue's target: below 1 % of the uncompensated deflection
loaded = compensate(robot, path.q[::20], path.wrench[::20], method="vjm", loaded=True)
print(f"loaded mode (nonlinear equilibrium, every 20th waypoint): residual "
      f"{100 * loaded.ratio:.2g} % of the deflection")
assert loaded.ratio < 0.01
import tempfile, pathlib
out = comp.write_joints(pathlib.Path(tempfile.mkdtemp()) / "commanded_joints.csv", robot)
print(out.read_text().splitlines()[0])
"""),
("md", r"""
## A task-space map

The stiffness map machine builders draw: a 40 × 40 grid of drill points on a horizontal plane
through the drill point, at the taught tool orientation, IK per cell on the taught posture's
branch (continued from cell to cell), unreachable cells masked. The result is a map like the
joint-space ones (`stiffkit.maps`): the same variables, NetCDF/Zarr files and resume, plus
the cell positions and a `reachable` flag. `stiffkit view ROBOT --map plane.nc` draws it as a
coloured slice next to the robot.
"""),
("code", r"""
grid = TaskGrid.plane(target[:3, 3], [1, 0, 0], [0, 1, 0], (-0.8, 0.6, 40), (-1.2, 1.2, 40))
plane = task_map(robot, grid, reference=taught)
i = int(np.flatnonzero(plane.reachable.values)[0])
single = stiffkit.cartesian_stiffness(robot, plane.q.values[i]).compliance
np.testing.assert_array_equal(plane.compliance.values[i], single)   # a cell = a single call
print(f"{plane.attrs['reachable_cells']} of {grid.n} cells reachable; branch rule: "
      f"{plane.attrs['branch_rule']}")
plot_task_map(plane, "k_min")
plt.show()
"""),
]
