r"""Rotations on plain arrays (batched over leading axes): exp, log, axis-angle, quaternions.

Conventions: a rotation vector :math:`\omega = \theta u` [rad] with
:math:`R = \exp([\omega]_\times)` (Rodrigues); quaternions ``(w, x, y, z)``; roll-pitch-yaw
as in URDF,
:math:`R = R_z(\text{yaw}) R_y(\text{pitch}) R_x(\text{roll})`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["skew", "exp3", "log3", "rotation_about", "minimal_rotation", "quat_to_rotation",
           "rotation_to_quat", "rpy_to_rotation", "check_rotation", "rotation_angle"]


def skew(v) -> np.ndarray:
    """``[v]×`` (..., 3, 3) of vectors (..., 3)."""
    v = np.asarray(v, dtype=float)
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -v[..., 2], v[..., 1]
    S[..., 1, 0], S[..., 1, 2] = v[..., 2], -v[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -v[..., 1], v[..., 0]
    return S


def exp3(w) -> np.ndarray:
    """``R = exp([w]×)`` (..., 3, 3) of rotation vectors (..., 3) [rad]."""
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w, axis=-1)
    small = th < 1e-4
    t = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th**2 / 6.0 + th**4 / 120.0, np.sin(t) / t)
    b = np.where(small, 0.5 - th**2 / 24.0 + th**4 / 720.0, (1.0 - np.cos(t)) / t**2)
    K = skew(w)
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)


def log3(R) -> np.ndarray:
    """Rotation vectors (..., 3) [rad], ``|ω| ∈ [0, π]``, of rotations (..., 3, 3).

    Exact near 0 (series) and near π (from the symmetric part, where ``sin θ`` vanishes).
    """
    R = np.asarray(R, dtype=float)
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    v = np.empty(R.shape[:-1])
    v[..., 0] = R[..., 2, 1] - R[..., 1, 2]
    v[..., 1] = R[..., 0, 2] - R[..., 2, 0]
    v[..., 2] = R[..., 1, 0] - R[..., 0, 1]  # 2 sin θ u
    s = 0.5 * np.sqrt((v * v).sum(axis=-1))
    th = np.arctan2(s, c)  # exact at both ends, no clipping needed
    small = th < 1e-4
    f = th / (2.0 * np.maximum(s, 1e-300))
    if np.any(small):
        th2 = th * th
        f = np.where(small, 0.5 + th2 / 12.0 + 7.0 * th2 * th2 / 720.0, f)
    out = f[..., None] * v
    near_pi = s < 1e-5
    if np.any(near_pi & (th > 1.0)):
        near_pi &= th > 1.0
        Rn = R[near_pi]
        cn = c[near_pi]
        cn = np.clip(cn, -1.0, 1.0)
        B = 0.5 * (Rn + np.swapaxes(Rn, -1, -2)) - cn[:, None, None] * np.eye(3)
        B = B / (1.0 - cn)[:, None, None]  # u uᵀ
        i = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        col = B[np.arange(len(B)), :, i]
        u = col / np.sqrt(np.maximum(col[np.arange(len(B)), i], 1e-300))[:, None]
        sign = np.where(np.sum(u * v[near_pi], axis=-1) < 0.0, -1.0, 1.0)
        out[near_pi] = (sign * th[near_pi])[:, None] * u
    return out


def rotation_angle(R) -> np.ndarray:
    """The angle [rad] of rotations (..., 3, 3), in [0, π]."""
    return np.linalg.norm(log3(R), axis=-1)


def rotation_about(axis, angle) -> np.ndarray:
    """Rotations (..., 3, 3) by ``angle`` (...) [rad] about the unit ``axis`` (3,)."""
    a = np.asarray(axis, dtype=float)
    ang = np.asarray(angle, dtype=float)
    return exp3(ang[..., None] * a)


def minimal_rotation(a, b) -> np.ndarray:
    """The smallest rotation (3, 3) that turns unit vector ``a`` into unit vector ``b``.

    For opposite vectors, a half turn about an axis normal to ``a``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = float(np.clip(a @ b, -1.0, 1.0))
    w = np.cross(a, b)
    s = float(np.linalg.norm(w))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        n = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(n) < 1e-6:
            n = np.cross(a, [0.0, 1.0, 0.0])
        return exp3(np.pi * n / np.linalg.norm(n))
    return exp3(w / s * np.arctan2(s, c))


def quat_to_rotation(quat) -> np.ndarray:
    """Rotations (..., 3, 3) of unit quaternions ``(w, x, y, z)`` (..., 4)."""
    qv = np.asarray(quat, dtype=float)
    w, x, y, z = qv[..., 0], qv[..., 1], qv[..., 2], qv[..., 3]
    R = np.empty(qv.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def rotation_to_quat(R) -> np.ndarray:
    """Unit quaternions ``(w, x, y, z)`` (..., 4), ``w >= 0``, of rotations (..., 3, 3)."""
    w = log3(R)
    th = np.linalg.norm(w, axis=-1)
    half = 0.5 * th
    k = np.where(th > 1e-12, np.sin(half) / np.where(th > 1e-12, th, 1.0), 0.5)
    q = np.concatenate([np.cos(half)[..., None], k[..., None] * w], axis=-1)
    return q


def rpy_to_rotation(rpy) -> np.ndarray:
    """``R_z(yaw) R_y(pitch) R_x(roll)`` (3, 3) from ``(roll, pitch, yaw)`` [rad] (URDF)."""
    r, p, y = (float(v) for v in rpy)
    return (rotation_about([0, 0, 1.0], y) @ rotation_about([0, 1.0, 0], p)
            @ rotation_about([1.0, 0, 0], r))


def check_rotation(R, what: str = "rotation") -> np.ndarray:
    """``R`` as a (3, 3) array, checked orthonormal with determinant +1 (to 1e-6)."""
    try:
        M = np.array(R, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a 3x3 rotation matrix, got {R!r}") from None
    if M.shape != (3, 3) or not np.all(np.isfinite(M)):
        raise InputError(f"{what} must be a finite 3x3 rotation matrix, got shape {M.shape}")
    err = float(np.max(np.abs(M.T @ M - np.eye(3))))
    if err > 1e-6 or np.linalg.det(M) < 0:
        raise InputError(
            f"{what} is not a rotation (orthonormal, determinant +1): |RᵀR - I| = {err:.3g}, "
            f"det = {np.linalg.det(M):.6g}")
    return M
