r"""Local refinement of scan minima along a branch: the free angle that minimises an objective.

On a branch ``θ(φ)`` the objective is ``f(φ) = F(θ(φ))`` and its derivative

.. math:: f'(\varphi) = \nabla F \cdot \frac{d\theta}{d\varphi}, \qquad
          J \frac{d\theta}{d\varphi} = [0;\ a],

taken either from the objective's analytic gradient (``gradient="analytic"``,
:meth:`~stiffkit.task.objectives.Objective.gradient`) or, by default, as the central
difference of ``F`` along the tangent line (``gradient="directional"``:
``(F(θ + δt) - F(θ - δt)) / 2δ``, exact to ``O(δ²)``, three batched evaluations per
candidate and step). A minimum bracketed by two grid points (``f' < 0`` on the left, ``> 0``
on the right) is found by the Illinois variant of regula falsi on ``f'`` (superlinear); every
candidate advances at once (one batched IK correction and objective evaluation per step).

Where a branch leaves the feasible set between two grid points (a joint limit, the smallest
singular value or the free-angle range), the boundary is located by bisection and the
objective taken there.
"""

from __future__ import annotations

import numpy as np

from .evaluation import Derivatives, Evaluation
from .kinematics import newton
from .scan import _tangent

__all__ = ["Problem", "refine_minima", "refine_boundaries"]

#: Step of the directional central difference [rad of the free angle].
DELTA = 1e-5


class Problem:
    """What refinement needs: chain, target, objective, method, feasibility rule."""

    def __init__(self, chain, target, objective, method, *, min_sigma: float = 0.0,
                 near=None, gradient: str = "directional", wrench=None):
        self.chain, self.target, self.objective, self.method = chain, target, objective, method
        self.wrench = None if wrench is None else np.asarray(wrench, dtype=float)
        self.min_sigma, self.near, self.gradient = float(min_sigma), near, gradient
        self.evaluations = 0

    def solve(self, theta, phi, tol: float = 1e-12):
        """Joint coordinates on the branch at free angles ``phi`` from guesses ``theta``."""
        res = newton(self.chain, theta, self.target.position, self.target.rotation_at(phi),
                     tol=tol, max_iter=8, max_step=0.2)
        return res

    def feasible(self, theta, jacobian) -> np.ndarray:
        _, within = self.chain.representative(theta, self.near)
        return within & (self.chain.sigma_min(jacobian) >= self.min_sigma)

    def values(self, theta) -> np.ndarray:
        """Objective values (n,) at joint coordinates (n, nv) (one batched evaluation)."""
        theta = np.atleast_2d(theta)
        self.evaluations += len(theta)
        q = self.chain.configurations(theta)
        ev = Evaluation(self.chain.robot, self.chain.frame, self.method, q,
                        axis=self.target.axis_world, wrench=self.wrench)
        return self.objective.values(ev)

    def slopes(self, theta, jacobian) -> tuple[np.ndarray, np.ndarray]:
        """``f`` and ``f' = df/dφ`` (n,) along the branch at converged points."""
        t = _tangent(jacobian, self.target.axis_world, self.chain.active)
        if self.gradient == "analytic":
            f = self.values(theta)
            g = np.empty(len(theta))
            for i, (x, ti) in enumerate(zip(theta, t, strict=True)):
                q = self.chain.configurations(x[None])[0]
                d = Derivatives(self.chain.robot, self.chain.frame, self.method, q,
                                axis=self.target.axis_world, wrench=self.wrench)
                grad = self.objective.gradient(d)
                if grad is None:
                    return self._directional(theta, t)
                g[i] = grad @ ti
            return f, g
        return self._directional(theta, t)

    def _directional(self, theta, t):
        n = len(theta)
        pts = np.concatenate([theta, theta + DELTA * t, theta - DELTA * t])
        v = self.values(pts)
        return v[:n], (v[n:2 * n] - v[2 * n:]) / (2.0 * DELTA)


def refine_minima(pb: Problem, theta, lo, hi, *, iterations: int = 30, xtol: float = 1e-10):
    """Minimise ``sign·f`` on ``[lo, hi]`` (n,) from branch points ``theta`` (n, nv) inside.

    Returns ``(phi, theta, value, ok)``: the refined free angles [rad], joint coordinates, the
    objective values and whether each candidate converged to a feasible interior minimum
    (False: keep the grid point).
    """
    s = pb.objective.sign
    n = len(theta)
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    ra = pb.solve(theta, a)
    rb = pb.solve(theta, b)
    fa, ga = pb.slopes(ra.theta, ra.jacobian)
    fb, gb = pb.slopes(rb.theta, rb.jacobian)
    ga, gb = s * ga, s * gb
    ok = ra.converged & rb.converged & (ga < 0) & (gb > 0)
    x, th, fx = 0.5 * (a + b), np.array(theta, dtype=float), np.full(n, np.nan)
    side = np.zeros(n, dtype=int)
    for _ in range(iterations):
        act = np.flatnonzero(ok & (b - a > xtol))
        if act.size == 0:
            break
        xa = (a[act] * gb[act] - b[act] * ga[act]) / (gb[act] - ga[act])
        xa = np.clip(xa, a[act] + 1e-3 * (b[act] - a[act]), b[act] - 1e-3 * (b[act] - a[act]))
        r = pb.solve(th[act], xa)
        conv = r.converged
        ok[act[~conv]] = False
        act, xa = act[conv], xa[conv]
        if act.size == 0:
            break
        f, g = pb.slopes(r.theta[conv], r.jacobian[conv])
        g = s * g
        x[act], th[act], fx[act] = xa, r.theta[conv], f
        left = g < 0
        # Illinois: halve the function value kept at the end that stays twice running
        ia, ib = act[left], act[~left]
        a[ia], ga[ia] = xa[left], g[left]
        gb[ia] *= np.where(side[ia] == -1, 0.5, 1.0)
        side[ia] = -1
        b[ib], gb[ib] = xa[~left], g[~left]
        ga[ib] *= np.where(side[ib] == 1, 0.5, 1.0)
        side[ib] = 1
        stop = np.abs(g) <= 1e-14 * np.maximum(np.abs(f), 1e-300)
        a[act[stop]] = b[act[stop]] = xa[stop]
    done = ok & np.isfinite(fx)
    if np.any(done):
        r = pb.solve(th[done], x[done])
        feas = r.converged & pb.feasible(r.theta, r.jacobian)
        idx = np.flatnonzero(done)
        ok[idx[~feas]] = False
        th[idx[feas]] = r.theta[feas]
    ok &= np.isfinite(fx)
    return x, th, fx, ok


def refine_boundaries(pb: Problem, theta_in, phi_in, phi_out, *, iterations: int = 26):
    """Bisect between feasible points ``(theta_in, phi_in)`` and infeasible free angles
    ``phi_out`` (n,) for the last feasible point. Returns ``(phi, theta, value)``."""
    x_in = np.array(phi_in, dtype=float)
    x_out = np.array(phi_out, dtype=float)
    th = np.array(theta_in, dtype=float)
    for _ in range(iterations):
        mid = 0.5 * (x_in + x_out)
        r = pb.solve(th, mid)
        feas = r.converged & pb.feasible(r.theta, r.jacobian)
        x_in = np.where(feas, mid, x_in)
        th = np.where(feas[:, None], r.theta, th)
        x_out = np.where(feas, x_out, mid)
    return x_in, th, pb.values(th)
