r"""The first natural frequency at many configurations: map indices and a joint-space map.

Method ``joints`` is batched: per sample only Pinocchio's ``crba`` runs (in a C-level ``map``);
then on the stack, with ``F = diag(c)`` the joint compliances of the elastic joints,

.. math:: A_s = F^{1/2} M_s F^{1/2}, \qquad A_s y = \mu y, \qquad \omega = \mu^{-1/2},

(:mod:`.eigen`'s problem; ``numpy.linalg.eigh`` on the stack). The share of mode ``r`` in the
tool's static compliance along a world axis ``d`` is :math:`(J_d F^{1/2} y_r)^2`, so the
*directional* first frequency needs the Jacobian the stiffness map has already gathered.
Method ``vjm`` calls the single-configuration model per sample (same numbers, slower).

Indices (Hz), for the map's dataset (:mod:`stiffkit.maps.dataset`) and its summaries:

``first_frequency``
    the lowest natural frequency;
``first_frequency_x`` (``_y``, ``_z``)
    the lowest natural frequency whose mode carries at least :data:`SHARE` of the tool's
    modal compliance along the world axis (:meth:`ModalResult.lowest_along`).
"""

from __future__ import annotations

import io
from collections import deque
from itertools import repeat

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..methods.joints import joint_compliances
from ..robot import Robot
from .bodies import armature, check_moving_inertia
from .eigen import MASSLESS_RTOL

__all__ = ["FREQUENCY_INDEX_UNITS", "FREQUENCY_INDEX_DESCRIPTIONS", "SHARE",
           "frequency_indices", "lowest_frequency_along", "first_frequency_map"]

#: Share of the tool's modal compliance along an axis that makes a mode count for it [-].
SHARE = 0.05

FREQUENCY_INDEX_UNITS = {"first_frequency": "Hz", "first_frequency_x": "Hz",
                         "first_frequency_y": "Hz", "first_frequency_z": "Hz"}
FREQUENCY_INDEX_DESCRIPTIONS = {
    "first_frequency": "lowest natural frequency (rigid links on the joint springs, URDF "
                       "inertias)",
    **{f"first_frequency_{a}": f"lowest natural frequency of a mode carrying >= {SHARE:g} of "
                               f"the tool's modal compliance along world {a}"
       for a in "xyz"},
}


def _directional(freq: np.ndarray, shares: np.ndarray) -> np.ndarray:
    """(n,) the lowest of ``freq`` (n, m; ascending) whose ``shares`` (n, m) reach SHARE of
    their sum; ``inf`` where none does."""
    total = shares.sum(axis=1, keepdims=True)
    hit = (shares >= SHARE * total) & (total > 0)
    f = np.where(hit, freq, np.inf)
    return f.min(axis=1)


def _joint_modes(robot: Robot, q: np.ndarray, frame: str, J: np.ndarray | None,
                 payload: float, use_armature: bool):
    """``freq`` (n, m) [Hz] ascending (``inf`` for massless directions) and, with ``J``, ``T``
    (n, 3, m): the tool's world translation per mode scaled so that ``(dᵀ T_r)²`` is mode
    ``r``'s share of the static compliance along ``d`` (zero for massless directions)."""
    from .joints_model import modal_model

    c = joint_compliances(robot)
    free = np.flatnonzero(c > 0.0)
    arm = armature(robot, use_armature)
    check_moving_inertia(robot, frame, "urdf", payload, arm, free)
    model = modal_model(robot, frame, "urdf", payload)
    data = model.createData()
    n, nv = len(q), robot.nv
    buffer = io.BytesIO()  # crba's matrices, appended by a C-level loop (no Python per sample)
    deque(map(buffer.write, map(pin.crba, repeat(model, n), repeat(data, n), q)), maxlen=0)
    M = np.frombuffer(buffer.getbuffer(), dtype=float).reshape(n, nv, nv)
    if np.any(arm):
        M = M + np.diag(arm)
    s = np.sqrt(c[free])
    if free.size < nv:
        M = M[:, free][:, :, free]
    A = M * s[None, :, None] * s[None, None, :]
    # ascending μ = 1/ω²; crba fills the upper triangle
    if J is None:
        mu, Y = np.linalg.eigvalsh(A, UPLO="U"), None
    else:
        mu, Y = np.linalg.eigh(A, UPLO="U")
        Y = Y[:, :, ::-1]
    mu = mu[:, ::-1]
    top = mu[:, :1]
    with np.errstate(divide="ignore", invalid="ignore"):
        freq = np.where(mu > MASSLESS_RTOL * top, 1.0 / np.sqrt(np.maximum(mu, 1e-300)),
                        np.inf) / (2.0 * np.pi)
    if J is None:
        return freq, None
    # tool motion per mode along world x, y, z: J F^{1/2} y (its square: the share)
    T = np.matmul(J[:, :3, free] * s, Y)
    return freq, np.where(np.isfinite(freq)[:, None, :], T, 0.0)


def _joints(robot: Robot, q: np.ndarray, frame: str, J: np.ndarray | None, payload: float,
            use_armature: bool) -> dict[str, np.ndarray]:
    freq, T = _joint_modes(robot, q, frame, J, payload, use_armature)
    out = {"first_frequency": freq[:, 0]}
    if T is not None:
        for k, a in enumerate("xyz"):
            out[f"first_frequency_{a}"] = _directional(freq, T[:, k] ** 2)
    return out


def lowest_frequency_along(robot: Robot, q, directions, *, method: str = "joints",
                           frame: str | None = None, jacobians=None, payload: float = 0.0,
                           armature: bool = True) -> np.ndarray:
    """The lowest natural frequency [Hz] whose mode carries at least :data:`SHARE` of the
    tool's modal compliance along ``directions`` (n, 3) (unit vectors, world axes, one per
    configuration of ``q`` (n, nq)), as :meth:`ModalResult.lowest_along` at each; ``inf``
    where no mode moves the tool that way. ``jacobians`` (n, 6, nv), the frame's
    world-aligned Jacobians, are computed when not given (method ``joints``)."""
    frame = robot.tip_frame if frame is None else frame
    q = np.ascontiguousarray(q, dtype=float).reshape(-1, robot.nq)
    d = np.asarray(directions, dtype=float).reshape(len(q), 3)
    if method == "joints":
        if jacobians is None:
            from ..maps.compute import FrameKinematics

            jacobians = FrameKinematics(robot, frame)(q).jacobian
        freq, T = _joint_modes(robot, q, frame, np.asarray(jacobians), float(payload),
                               armature)
        return _directional(freq, np.einsum("si,sir->sr", d, T) ** 2)
    if method == "vjm":
        from .api import modal

        return np.array([modal(robot, qi, method=method, frame=frame, payload=payload,
                               armature=armature).lowest_along(di, share=SHARE)
                         for qi, di in zip(q, d, strict=True)])
    raise InputError(f"frequency indices support methods joints and vjm, not {method!r}")


def _single(robot: Robot, q: np.ndarray, method: str, frame: str, payload: float,
            use_armature: bool) -> dict[str, np.ndarray]:
    from .api import modal

    out = {k: np.empty(len(q)) for k in FREQUENCY_INDEX_UNITS}
    for i, qi in enumerate(q):
        r = modal(robot, qi, method=method, frame=frame, payload=payload,
                  armature=use_armature)
        out["first_frequency"][i] = r.first_frequency
        for a in "xyz":
            out[f"first_frequency_{a}"][i] = r.lowest_along(a, share=SHARE)
    return out


def frequency_indices(robot: Robot, q, *, method: str = "joints", frame: str | None = None,
                      jacobians=None, payload: float = 0.0, armature: bool = True,
                      directions: bool = True) -> dict[str, np.ndarray]:
    """The frequency indices (module docstring) at configurations ``q`` (n, nq) [Hz].

    ``jacobians`` (n, 6, nv): the frame's world-aligned Jacobians (the stiffness map's kernel
    has them); method ``joints`` needs them for the directional indices. ``directions=False``
    gives ``first_frequency`` only (eigenvalues without eigenvectors: about twice as fast).
    """
    frame = robot.tip_frame if frame is None else frame
    q = np.ascontiguousarray(q, dtype=float).reshape(-1, robot.nq)
    if method == "joints":
        return _joints(robot, q, frame, jacobians if directions else None, float(payload),
                       armature)
    if method == "vjm":
        out = _single(robot, q, method, frame, float(payload), armature)
        return out if directions else {"first_frequency": out["first_frequency"]}
    raise InputError(f"frequency maps support methods joints and vjm, not {method!r}")


def first_frequency_map(robot: Robot, configurations, *, method: str = "joints",
                        frame: str | None = None, payload: float | None = None,
                        armature: bool = True, directions: bool = True,
                        stiffness: bool = False, chunk: int = 8192):
    """A joint-space map of the first natural frequency (an ``xarray.Dataset``).

    Parameters
    ----------
    configurations : Sampler or array-like (n, nq)
        As :func:`stiffkit.maps.stiffness_map`.
    method : {"joints", "vjm"}
    payload : float, optional
        Point mass [kg] at ``frame``'s origin.
    directions : bool
        Also ``first_frequency_x/_y/_z`` (the modes' shares along the world axes).
    stiffness : bool
        Also hold the stiffness map's variables (``compliance``, its indices) in the dataset.
    chunk : int
        Samples per batch (memory only).

    Returns
    -------
    xarray.Dataset
        ``q``, ``position`` [m] and the frequency indices [Hz] (``first_frequency`` and
        ``first_frequency_x/_y/_z``), with the map's attributes; in this
        process (for many samples on many workers, the stiffness map's own driver takes the
        same kernel, :class:`stiffkit.maps.compute.MapKernel` ``frequencies=True``).
    """
    from .._optional import require
    from ..maps.compute import MapKernel, compute_block
    from ..maps.dataset import build_dataset, variable_schema
    from ..maps.samplers import as_sampler

    require("xarray", needed_for="frequency maps")
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot from stiffkit.load_robot, got {type(robot).__name__}")
    if method not in ("joints", "vjm"):
        raise InputError(f"frequency maps support methods joints and vjm, not {method!r}")
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise InputError(f"chunk must be a positive integer, got {chunk!r}")
    frame = robot.tip_frame if frame is None else frame
    robot.frame_id(frame)
    sampler = as_sampler(configurations, robot)
    kernel = MapKernel(method, frame, None, frequencies=True, payload=payload or 0.0,
                       armature=armature, directions=directions, stiffness=stiffness)
    sampler.check(robot)
    n = sampler.count(robot)
    parts = [compute_block(robot, sampler.block(robot, a, min(a + chunk, n)), kernel)
             for a in range(0, n, chunk)]
    arrays = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    schema = variable_schema(robot, deflection=False, frequencies=True, stiffness=stiffness,
                             directions=directions)
    attrs = {"title": f"first-frequency map of {robot.name} ({method}) at frame {frame}",
             "robot": robot.name, "method": method, "frame": frame,
             "reference_frame": "LOCAL_WORLD_ALIGNED", "payload": float(payload or 0.0),
             "payload_units": "kg", "mass": "urdf", "armature": int(bool(armature)),
             "joint_names": ", ".join(robot.joint_names)}
    attrs.update(sampler.attrs(robot))
    return build_dataset(arrays, schema, attrs)
