CELLS = [
("md", r"""
# Workspace stiffness maps

How stiff is a UR5 across its workspace, and where is it softest? `stiffkit.maps` computes the
Cartesian compliance at many configurations in one call — batched over stacked Pinocchio
Jacobians — and returns a labelled `xarray.Dataset`: the configuration `q`, the tool position
[m], the 6×6 compliance at the tool frame's origin with world axes (`LOCAL_WORLD_ALIGNED`), the
scalar stiffness indices of `stiffkit.indices` and, under a load, the deflection.

The UR5's spec bundled with stiffkit holds **estimated** joint springs and aluminium tube links:
the absolute numbers illustrate the method, not a particular arm.
"""),
("code", r"""
import numpy as np
import matplotlib.pyplot as plt
import stiffkit
from stiffkit.maps import (GridSampler, SobolSampler, load_map, map_summary, plot_binned,
                           plot_grid_slice, plot_index_histograms, stiffness_map)

robot = stiffkit.load_robot("ur5")
sampler = SobolSampler(2048, seed=1)          # scrambled Sobol' points within the joint limits
ds = stiffness_map(robot, sampler, method="vjm", payload=5.0, progress=False)
ds
"""),
("md", r"""
Every entry is what a single `stiffkit.cartesian_stiffness` call gives at that configuration,
bit for bit: the map repeats the single call's floating-point operations, in the same order, on
the stacked samples (see `stiffkit.maps.compute`):
"""),
("code", r"""
i = 123
single = stiffkit.cartesian_stiffness(robot, ds.q.values[i], method="vjm").compliance
C = ds.compliance.values[i]
print("identical to the single call:", np.array_equal(C, single))
np.testing.assert_array_equal(C, single)
print("tool at", ds.position.values[i], "m;  k_min =", f"{float(ds.k_min[i]):.4g}",
      ds.k_min.units, ";  deflection under 5 kg:", ds.deflection.values[i, :3] * 1e3, "mm")
"""),
("md", r"""
## Global indices

`map_summary` gives the distribution of every index over the map in one table (statistics over
the finite samples; units in the `unit` column). `k_min` is the smallest translational stiffness
under a pure force, $1/\lambda_{max}(C_{tt})$ [N/m]; `condition` is $k_{max}/k_{min}$.
"""),
("code", r"""
map_summary(ds)[["unit", "mean", "min", "p5", "p50", "p95", "max"]]
"""),
("code", r"""
plot_index_histograms(ds, ["k_min", "k_max", "condition", "kr_min"], bins=30)
plt.show()
"""),
("md", r"""
Where is the arm softest? A 3-D scatter of the tool positions would show only the outer shell
of the workspace. `plot_binned` bins the samples over the tool's radius $\sqrt{x^2 + y^2}$ and
height $z$ (world frame) and colours each bin by the median `k_min` of the samples in it
(`statistic="min"` shows the softest pose reaching each bin; white bins are out of reach): the
stiffness drops as the arm stretches out.
"""),
("code", r"""
plot_binned(ds, "k_min", statistic="median")
plt.show()
r = np.linalg.norm(ds.position.values[:, :2], axis=1)
correlation = float(np.corrcoef(r, np.log(ds.k_min.values))[0, 1])
print("correlation of log k_min with the horizontal reach:", round(correlation, 2))
assert correlation < 0  # softer farther out
"""),
("md", r"""
## Grid maps

A `GridSampler` puts the samples on a full grid (the last joint varies fastest), so a map can be
sliced. The planar 2R arm of Gonçalves et al. (2016) over both joint angles, with joint springs
and link beams (`vjm`): `k_min` depends on the elbow angle only, since the shoulder turns the
whole arm. With joint springs only (`joints`) the planar arm has no compliance along z at all:
the joints hold it rigidly out of its plane. A rigid direction is infinitely stiff, so `k_max`
is infinite at every sample — the summary counts such samples (`n_inf`) instead of averaging
them — while `k_min`, the softest in-plane stiffness $1/\lambda_{max}(C_{tt})$, stays finite
(the convention of `stiffkit.indices` for rank-deficient compliances).
"""),
("code", r"""
planar = stiffkit.load_robot("planar_2r")
grid = stiffness_map(planar, GridSampler([61, 61]), method="vjm", progress=False)
joints_only = stiffness_map(planar, GridSampler([61, 61]), method="joints", progress=False)
columns = ["unit", "n_finite", "n_inf", "min", "max"]
print("vjm:\n", map_summary(grid, indices=["k_min", "k_max"])[columns])
print("joints:\n", map_summary(joints_only, indices=["k_min", "k_max"])[columns])
assert np.isinf(joints_only.k_max.values).all() and np.isfinite(joints_only.k_min.values).all()
plot_grid_slice(grid, "k_min")
plt.show()
"""),
("md", r"""
## Long maps: on disk, resumable, in parallel

With `out=` each chunk is saved to `<out>.parts/` as soon as it is finished, and the map is
assembled into a NetCDF (`.nc`) or Zarr (`.zarr`) file at the end. An interrupted map (Ctrl-C, a
killed process) resumes where it stopped when called again with the same arguments; `load_map`
refuses an incomplete file with a message that says so. `workers=K` spreads the chunks over
local processes, `scheduler="local"` or a scheduler address over a Dask cluster — with the
same numbers as the serial run.

From the command line: `stiffkit map ur5 --samples 1000000 --method vjm --workers 2 --out
ur5.zarr`, then `stiffkit map-plot ur5.zarr --index k_min`. A second run on the same file is
refused while the first holds it (`ur5.zarr.lock` names its PID); SIGTERM stops a run like
Ctrl-C, and a full disk stops it with one line; the finished chunks are kept either way.
"""),
("code", r"""
import tempfile, pathlib, xarray as xr

folder = pathlib.Path(tempfile.mkdtemp())
on_disk = stiffness_map(robot, sampler, method="vjm", payload=5.0, workers=2, progress=False,
                        out=folder / "ur5.nc")
xr.testing.assert_identical(on_disk.load(), ds)     # same numbers as the in-memory serial map
with load_map(folder / "ur5.nc") as saved:
    print(saved.attrs["sampler_description"], "| spec sha256", saved.attrs["spec_sha256"][:12],
          "| complete:", int(saved.attrs["complete"]))
"""),
]
