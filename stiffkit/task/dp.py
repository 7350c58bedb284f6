r"""Dynamic programming over the states of a path: the cheapest sequence within a joint-step
bound.

.. math:: V_k(s) = f_k(s) + \min_{s' : |θ_k(s) - θ_{k-1}(s')|_\infty \le δ} V_{k-1}(s')

Angles of joints whose range spans a full turn are compared modulo 2π (:func:`distance`) and
unwound afterwards, waypoint by waypoint, to the 2π-equivalent nearest the previous one
(:func:`unwind`).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import PathNotFollowable

__all__ = ["dynamic_programme", "distance", "unwind"]


def distance(chain, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Largest joint move (|A|, |B|) between states, angles over a full turn wrapped."""
    wrap = chain.angular & ((chain.upper - chain.lower) >= 2 * np.pi - 1e-9)
    d = A[:, None, :] - B[None, :, :]
    d = np.where(wrap, (d + np.pi) % (2 * np.pi) - np.pi, d)
    return np.abs(d)


def dynamic_programme(chain, rep, feas, cost, step, n) -> np.ndarray:
    """The state index per waypoint of the cheapest sequence within the joint-step bound."""
    S = rep.shape[1]
    V = np.where(feas[0], cost[0], np.inf)
    back = np.zeros((n, S), dtype=np.int32)
    if not np.any(np.isfinite(V)):
        raise PathNotFollowable("waypoint 0 (the first row) has no posture within the joint "
                                "limits (and σ_min bound)", waypoint=0)
    for k in range(1, n):
        prev = np.flatnonzero(np.isfinite(V))
        cur = np.flatnonzero(feas[k])
        if cur.size == 0:
            raise PathNotFollowable(
                f"waypoint {k} (row {k + 1}) has no posture within the joint limits (and σ_min "
                "bound): it is out of reach or the limits exclude it", waypoint=k)
        D = distance(chain, rep[k - 1, prev], rep[k, cur])  # (p, c, nv)
        allowed = np.all(D <= step, axis=2)
        total = np.where(allowed, V[prev][:, None], np.inf)
        best = np.argmin(total, axis=0)
        Vk = np.full(S, np.inf)
        Vk[cur] = total[best, np.arange(cur.size)] + cost[k, cur]
        if not np.any(np.isfinite(Vk)):
            ratio = np.max(D / step, axis=2)
            p, c = np.unravel_index(np.argmin(ratio), ratio.shape)
            j = int(np.argmax(D[p, c] / step))
            need = float(D[p, c, j])
            name = chain.robot.joints[j].name
            raise PathNotFollowable(
                f"no posture sequence meets the joint-step bound between waypoints {k - 1} and "
                f"{k} (rows {k} and {k + 1}): the smallest step there moves joint {name!r} by "
                f"{need:.4g} {chain.robot.joints[j].position_unit} ({math.degrees(need):.3g}°) "
                f"against a bound of {step[j]:.4g}; raise max_joint_step to at least that",
                waypoint=k, needed=need)
        back[k, cur] = prev[best]
        V = Vk
    picks = np.empty(n, dtype=int)
    picks[-1] = int(np.argmin(V))
    for k in range(n - 1, 0, -1):
        picks[k - 1] = back[k, picks[k]]
    return picks


def unwind(chain, theta, step) -> np.ndarray:
    """Joint values continuous along the path: each wrapped angle moved to the 2π-equivalent
    nearest its predecessor (within the limits)."""
    out = np.array(theta, dtype=float)
    for k in range(1, len(out)):
        d = chain.wrapped_difference(out[k], out[k - 1])
        cand = out[k - 1] + d
        inside = (cand >= chain.lower - 1e-12) & (cand <= chain.upper + 1e-12)
        wrap = chain.angular & ((chain.upper - chain.lower) >= 2 * np.pi - 1e-9)
        use = wrap & inside
        out[k] = np.where(use, cand, out[k])
        bad = np.abs(out[k] - out[k - 1]) > step + 1e-9
        if np.any(bad):
            j = int(np.flatnonzero(bad)[0])
            name = chain.robot.joints[j].name
            raise PathNotFollowable(
                f"joint {name!r} winds past its limit at waypoint {k} (row {k + 1}): following "
                "the path continuously would leave [{:.4g}, {:.4g}]".format(
                    chain.lower[j], chain.upper[j]), waypoint=k)
    return out
