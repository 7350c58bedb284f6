r"""Sparse (and dense) symmetric positive definite factorisations behind one interface.

Back-ends, fastest first where importable:

* ``"pardiso"`` — Intel MKL PARDISO, symmetric positive definite (``pypardiso``);
* ``"cholmod"`` — Cholesky of SuiteSparse (``scikit-sparse``), simplicial or supernodal;
* ``"band"`` — LAPACK's banded Cholesky (``dpbtrf``/``dpbtrs`` through SciPy) of the matrix
  in a reverse Cuthill–McKee order: for structures that are long and slender (towers,
  multi-bay frames, serial robots) its cost is ``n b²`` for a half-bandwidth of ``b`` unknowns,
  with no symbolic phase; always present;
* ``"splu"`` — SciPy's SuperLU in symmetric mode without row pivoting (an :math:`LDL^T` in
  effect); always present;
* ``"dense"`` — LAPACK Cholesky of the dense matrix, for robot-sized models.

``"auto"`` picks dense below :data:`DENSE_SIZE` unknowns, splu below :data:`SMALL_SIZE`,
else band when the reverse Cuthill–McKee half-bandwidth is at most :data:`BAND_MAX`
unknowns (:func:`prefer_band`), else pardiso, else cholmod, else splu. Each
back-end takes the *lower triangle* (CSC, with the diagonal) of a matrix already in a
fill-reducing order, so none of them reorders.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import importlib
import importlib.util
import warnings

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import InputError, MissingExtra

__all__ = ["BACKENDS", "available_backends", "choose_backend", "make_factor"]

BACKENDS = ("auto", "cholmod", "pardiso", "band", "splu", "dense")
#: Below this many unknowns ``"auto"`` uses a dense LAPACK Cholesky (robot-sized models).
DENSE_SIZE = 200
#: Below this many unknowns ``"auto"`` uses SuperLU (the others' set-up costs more than it saves).
SMALL_SIZE = 500
#: PARDISO runs on one MKL thread below this many unknowns, on MKL's default above.
PARDISO_THREADED_SIZE = 150_000
#: From this many unknowns on, CHOLMOD factorises supernodally (simplicial below: faster there).
CHOLMOD_SUPERNODAL_SIZE = 50_000
#: ``"auto"`` takes the band back-end up to this half-bandwidth [unknowns]: its ``n b²`` flops
#: then stay below 1e5 per unknown (see :func:`prefer_band` for measurements).
BAND_MAX = 300
#: Up to this half-bandwidth the band back-end runs on one BLAS thread: OpenBLAS's threads cost
#: more than they bring to the small blocks of ``dpbtrf`` (half-bandwidth 125: 2,280 unknowns
#: 2.0 ms on one thread vs 2.3 ms on two, 218,000 unknowns 0.25 s vs 0.28 s; 300: 0.066 s vs
#: 0.068 s for 20,000; measured on 2 cores).
BAND_ONE_THREAD_MAX = BAND_MAX


@functools.lru_cache(maxsize=1)
def _blas_libraries():
    """The OpenBLAS libraries loaded in this process (threadpoolctl), or None."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - a dependency; without it BLAS keeps its threads
        return None
    return ThreadpoolController().select(internal_api="openblas")


@contextlib.contextmanager
def _one_blas_thread(enabled: bool = True):
    """Run the block on one OpenBLAS thread (if ``enabled``), then restore the count."""
    libraries = _blas_libraries() if enabled else None
    if not libraries:
        yield
        return
    with libraries.limit(limits=1):
        yield


class NumericallySingular(Exception):
    """Internal: the factorisation failed or found a (near) zero pivot."""


@functools.lru_cache(maxsize=1)
def available_backends() -> tuple[str, ...]:
    """Back-ends that work here (their packages import and find their libraries), e.g.
    ``("splu", "dense")``; checked once per process."""
    out = []
    if importlib.util.find_spec("pypardiso") is not None:
        try:
            pardiso_solver().free_memory(everything=True)
            out.append("pardiso")
        except Exception:  # noqa: BLE001 - no MKL runtime: PARDISO is just not available
            pass
    if importlib.util.find_spec("sksparse") is not None:
        try:
            importlib.import_module("sksparse.cholmod")
            out.append("cholmod")
        except ImportError:
            pass
    out += ["band", "splu", "dense"]
    return tuple(out)


def choose_backend(backend: str, n: int) -> str:
    """The back-end ``"auto"`` (or an explicit choice) means for ``n`` unknowns."""
    if backend not in BACKENDS:
        raise InputError(f"unknown solver backend {backend!r}; valid: {', '.join(BACKENDS)}")
    have = available_backends()
    if backend == "auto":
        if n < DENSE_SIZE:
            return "dense"
        if n < SMALL_SIZE:
            return "splu"
        if "pardiso" in have:
            return "pardiso"
        if "cholmod" in have:
            return "cholmod"
        return "splu"
    if backend not in have:
        package = {"cholmod": "scikit-sparse", "pardiso": "pypardiso"}[backend]
        raise MissingExtra(f"solver backend {backend!r} needs the package {package!r}")
    return backend


def prefer_band(auto_choice: str, n: int) -> bool:
    """Whether ``"auto"`` should try the band back-end instead of ``auto_choice`` for ``n``
    unknowns (taken when the band turns out no wider than :data:`BAND_MAX`): instead of the
    sparse back-ends (SuperLU, PARDISO, CHOLMOD), whatever their size (below
    :data:`DENSE_SIZE` unknowns ``"auto"`` is dense and stays so).

    Measured side by side on the frames of ``benchmarks/msa_scaling.py`` (half-bandwidth
    about 125): 96 elements band 2.1 ms, SuperLU 3.3 ms; 1,025 elements band 6.9 ms, PARDISO
    11 ms, SuperLU 20 ms; 9,990 elements band 0.062 s, PARDISO 0.089 s; 99,970 elements band
    0.70 s and 483 MiB, PARDISO 0.79 s and 683 MiB, SuperLU 1.9 s and 791 MiB.
    """
    return auto_choice in ("splu", "pardiso", "cholmod") and n >= DENSE_SIZE


class _Splu:
    def __init__(self, low: sp.csc_matrix):
        a = (low + low.T - sp.diags(low.diagonal())).tocsc()
        try:
            self.lu = spla.splu(
                a,
                permc_spec="NATURAL",  # ``a`` comes permuted by :func:`fill_reducing_order`
                diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
            )
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise NumericallySingular(str(exc)) from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self.lu.solve(b)


class _Band:
    """Cholesky of the lower band (LAPACK ``dpbtrf``); the half-bandwidth is the matrix's own."""

    #: Columns per pass when the band is filled (bounds the index temporaries).
    COLUMNS = 16_384

    def __init__(self, low: sp.csc_matrix, band: np.ndarray | None = None):
        if band is not None:  # filled by the assembly (``assemble_reduced(band=True)``)
            self.bandwidth = band.shape[0] - 1
            self._factorise(band)
            return
        n = low.shape[0]
        low.sort_indices()  # the last entry of each column is then its lowest row
        ptr, rows, vals = low.indptr, low.indices, low.data
        nonempty = np.diff(ptr) > 0
        last = rows[ptr[1:][nonempty] - 1] - np.flatnonzero(nonempty)
        self.bandwidth = int(last.max(initial=0))
        # LAPACK lower band storage ab[i - j, j] = K[i, j], column-major so that dpbtrf
        # factorises it in place (a C-ordered array would be copied first)
        ab = np.zeros((self.bandwidth + 1, n), order="F")
        flat = ab.reshape(-1, order="F")  # a view: ab[i - j, j] is flat[(b + 1) j + i - j]
        for c0 in range(0, n, self.COLUMNS):
            c1 = min(c0 + self.COLUMNS, n)
            a, b = ptr[c0], ptr[c1]
            col = np.repeat(np.arange(c0, c1), np.diff(ptr[c0:c1 + 1]))
            flat[self.bandwidth * col + rows[a:b]] = vals[a:b]
        self._factorise(ab)

    def _factorise(self, ab: np.ndarray) -> None:
        self.one_thread = self.bandwidth <= BAND_ONE_THREAD_MAX
        try:
            with _one_blas_thread(self.one_thread):
                self.factor = scipy.linalg.cholesky_banded(ab, lower=True, overwrite_ab=True,
                                                           check_finite=False)
        except np.linalg.LinAlgError as exc:  # not positive definite
            raise NumericallySingular(str(exc)) from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        with _one_blas_thread(self.one_thread):
            return scipy.linalg.cho_solve_banded((self.factor, True), b, check_finite=False)


class _Dense:
    def __init__(self, low: sp.csc_matrix):
        a = low.toarray()
        try:
            self.factor = scipy.linalg.cho_factor(a, lower=True, check_finite=False)
        except np.linalg.LinAlgError as exc:  # not positive definite
            raise NumericallySingular(str(exc)) from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        return scipy.linalg.cho_solve(self.factor, b, check_finite=False)


class _Cholmod:
    def __init__(self, a: sp.csc_matrix):  # CHOLMOD reads the lower triangle
        from sksparse.cholmod import CholmodError, cholesky

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                mode = "simplicial" if a.shape[0] < CHOLMOD_SUPERNODAL_SIZE else "supernodal"
                self.factor = cholesky(a, ordering_method="natural", mode=mode)
        except (CholmodError, Warning) as exc:  # not positive definite
            raise NumericallySingular(str(exc)) from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self.factor(b)


def pardiso_solver(mtype: int = 2):
    """A PyPardisoSolver; the MKL library path found by the first one is reused (the search
    of ``sys.prefix`` costs about 0.4 s per instance)."""
    import os

    import pypardiso

    if "PYPARDISO_MKL_RT" not in os.environ:
        path = _mkl_rt_path()
        if path:
            os.environ["PYPARDISO_MKL_RT"] = path
    solver = pypardiso.PyPardisoSolver(mtype=mtype)
    name = getattr(solver.libmkl, "_name", None)
    if name and "PYPARDISO_MKL_RT" not in os.environ:
        os.environ["PYPARDISO_MKL_RT"] = name
    return solver


def _mkl_rt_path() -> str | None:
    """Path of ``libmkl_rt`` from the installed ``mkl`` distribution's file list, if any."""
    from importlib import metadata

    try:
        files = metadata.files("mkl") or []
    except metadata.PackageNotFoundError:
        return None
    for f in sorted(files, key=lambda p: len(str(p))):
        if "mkl_rt" in f.name and ".so" in f.name:
            return str(f.locate())
    return None


@contextlib.contextmanager
def _mkl_threads(solver, threads: int | None):
    """Run PARDISO with ``threads`` MKL threads (``None``: MKL's default), then restore."""
    setter = getattr(solver.libmkl, "MKL_Set_Num_Threads_Local", None) if threads else None
    if setter is None:
        yield
        return
    setter.restype, setter.argtypes = ctypes.c_int, [ctypes.c_int]
    previous = setter(threads)
    try:
        yield
    finally:
        setter(previous)


class _Pardiso:
    def __init__(self, low: sp.csc_matrix):
        import pypardiso

        n = low.shape[0]
        # two threads that wait on each other cost more than they save on a shared machine
        # for all but large systems
        self.threads = 1 if n < PARDISO_THREADED_SIZE else None
        low.sort_indices()
        # the CSC arrays of the lower triangle are the CSR arrays of the upper triangle
        self.a = sp.csr_matrix((low.data, low.indices, low.indptr), shape=low.shape)
        self.solver = pardiso_solver(mtype=2)
        self.solver.set_iparm(1, 1)  # iparm given explicitly
        self.solver.set_iparm(2, 2)  # (unused with a user permutation)
        self.solver.set_iparm(5, 1)  # user permutation: identity, ``a`` is already ordered
        self.solver.set_iparm(10, 13)  # pivot perturbation 1e-13 (default for mtype 2)
        self.solver.perm = np.arange(1, n + 1, dtype=np.int32)
        try:
            with _mkl_threads(self.solver, self.threads):
                self.solver.factorize(self.a)
        except pypardiso.pardiso_wrapper.PyPardisoError as exc:  # -4: zero pivot
            raise NumericallySingular(str(exc)) from exc

    def solve(self, b: np.ndarray) -> np.ndarray:
        with _mkl_threads(self.solver, self.threads):
            return self.solver.solve(self.a, np.asfortranarray(b))

    def __del__(self):
        try:
            self.solver.free_memory(everything=True)
        except Exception:  # noqa: BLE001 - best effort at interpreter shutdown
            pass


_CLASSES = {"splu": _Splu, "band": _Band, "cholmod": _Cholmod, "pardiso": _Pardiso,
            "dense": _Dense}


def make_factor(backend: str, lower: sp.csc_matrix, band: np.ndarray | None = None):
    """Factorise ``lower`` (lower triangle of an SPD matrix) with a concrete ``backend``;
    the result has ``solve(b)``. Raises :class:`NumericallySingular` if it is not SPD.

    ``band``: for ``"band"``, the same matrix already in LAPACK lower band storage (Fortran
    order; factorised in place)."""
    if band is not None and backend == "band":
        return _Band(lower, band)
    return _CLASSES[backend](lower)
