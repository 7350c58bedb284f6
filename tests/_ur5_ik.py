"""Closed-form inverse kinematics of the UR5 (Hawkins 2013), the tests' independent reference.

K. P. Hawkins, "Analytic inverse kinematics for the Universal Robots UR-5/UR-10 arms",
Georgia Institute of Technology, 2013: two shoulder angles θ1, two wrist angles ±θ5 for each,
two elbow angles ±θ3 for each pair, so up to eight solutions.
"""

from __future__ import annotations

import numpy as np

# UR5 DH parameters (Universal Robots; Hawkins 2013, Table 1) [m, rad]
D1, A2, A3, D4, D5, D6 = 0.089159, -0.42500, -0.39225, 0.10915, 0.09465, 0.0823
DH = [(0, D1, np.pi / 2), (A2, 0, 0), (A3, 0, 0), (0, D4, np.pi / 2), (0, D5, -np.pi / 2),
      (0, D6, 0)]
#: example-robot-data's base_link is the DH base frame turned by π about z.
BASE = np.diag([-1.0, -1.0, 1.0, 1.0])


def _dh(a, d, al, th):
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1.0]])


def ur5_analytic_ik_batch(T_urdf):
    """Hawkins' eight branches (N, 8, 6) for tool0 poses (N, 4, 4) in base_link, angles in
    (-π, π], NaN where a branch is not real."""
    T = np.linalg.inv(BASE) @ np.asarray(T_urdf, dtype=float)
    n = len(T)
    out = np.full((n, 8, 6), np.nan)
    p05 = T @ np.array([0, 0, -D6, 1.0])
    psi = np.arctan2(p05[:, 1], p05[:, 0])
    r = np.hypot(p05[:, 0], p05[:, 1])
    with np.errstate(invalid="ignore"):
        phi = np.arccos(D4 / r)
        for a, s1 in enumerate((1.0, -1.0)):
            t1 = psi + s1 * phi + np.pi / 2
            c5 = (T[:, 0, 3] * np.sin(t1) - T[:, 1, 3] * np.cos(t1) - D4) / D6
            for b, s5 in enumerate((1.0, -1.0)):
                t5 = s5 * np.arccos(c5)
                sn5 = np.sin(t5)
                T16 = np.linalg.inv(_dh_batch(*DH[0], t1)) @ T
                T61 = np.linalg.inv(T16)
                t6 = np.arctan2(-T61[:, 1, 2] / sn5, T61[:, 0, 2] / sn5)
                T14 = T16 @ np.linalg.inv(_safe(_dh_batch(*DH[4], t5) @ _dh_batch(*DH[5], t6)))
                p13 = (T14 @ np.array([0, -D4, 0, 1.0]))[:, :3]
                c3 = (np.sum(p13 * p13, axis=1) - A2**2 - A3**2) / (2 * A2 * A3)
                for c, s3 in enumerate((1.0, -1.0)):
                    t3 = s3 * np.arccos(c3)
                    t2 = -np.arctan2(p13[:, 1], -p13[:, 0]) + np.arcsin(
                        A3 * np.sin(t3) / np.linalg.norm(p13, axis=1))
                    T34 = np.linalg.inv(_safe(_dh_batch(*DH[1], t2) @ _dh_batch(*DH[2], t3))) \
                        @ T14
                    t4 = np.arctan2(T34[:, 1, 0], T34[:, 0, 0])
                    q = np.stack([t1, t2, t3, t4, t5, t6], axis=1)
                    out[:, 4 * a + 2 * b + c] = (q + np.pi) % (2 * np.pi) - np.pi
    return out


def _safe(M):
    """Non-finite matrices replaced by the identity (their branch is NaN anyway)."""
    bad = ~np.all(np.isfinite(M), axis=(1, 2))
    M = M.copy()
    M[bad] = np.eye(4)
    return M


def _dh_batch(a, d, al, th):
    th = np.asarray(th, dtype=float)
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    M = np.zeros(th.shape + (4, 4))
    M[..., 0, 0], M[..., 0, 1], M[..., 0, 2], M[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    M[..., 1, 0], M[..., 1, 1], M[..., 1, 2], M[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    M[..., 2, 1], M[..., 2, 2], M[..., 2, 3] = sa, ca, d
    M[..., 3, 3] = 1.0
    return M


def ur5_analytic_ik(T_urdf):
    """All real solutions (Hawkins 2013), angles in (-π, π], for one tool0 pose."""
    sols = ur5_analytic_ik_batch(np.asarray(T_urdf, dtype=float)[None])[0]
    return sols[np.all(np.isfinite(sols), axis=1)]
