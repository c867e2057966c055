"""Thin ctypes binding of Intel MKL PARDISO for a symmetric matrix factorized once, solved often.

``pypardiso`` (optional dependency) supplies MKL (``mkl_rt``, found by :func:`_mkl_rt`). Its
own ``solve`` is not used in the eigen-solver because every call (ARPACK calls it tens of
times) checks the matrix again (``np.diff(indptr).all()``, a full ``array_equal`` of the stored
copy or a SHA1 of all three CSR arrays) and converts ``indptr``/``indices`` to new 1-based int32
arrays, and its ``factorize`` keeps a full copy of the matrix. Here the upper triangle is passed
once, as zero-based int32 arrays kept alive by the object (``iparm[34] = 1``), the phases are
called explicitly: 11 (analysis, METIS nested-dissection ordering), 22 (numerical
factorization), 33 (solve, any number of right-hand sides at once), -1 (release) on ``free()``
/ garbage collection.

Storage: CSR (``iparm[36] = 0``) or, for a matrix made of dense ``b x b`` blocks (a solid's
3 x 3 node blocks), block CSR (``iparm[36] = b``: the ``scipy.sparse.bsr_matrix`` of the upper
block triangle, row-major blocks as zero-based MKL expects, diagonal blocks stored whole). The
block form is the same matrix, so the factor has the same fill, but the ordering and the
symbolic factorization work on the node graph: at 112k DOF the analysis memory that PARDISO
keeps (``iparm[15]``) drops from 133 MB to 22 MB and the analysis runs 3x faster
(measured on the 112k-DOF ring of ``synchrofem/bench/modal.py``).

Matrix types: 2 (real symmetric positive definite, Cholesky) or -2 (real symmetric indefinite,
Bunch-Kaufman with pivot perturbation 1e-8 and up to 2 steps of iterative refinement). Both store
only the upper triangle, half the memory of the nonsymmetric type 11.
"""

from __future__ import annotations

import ctypes
import glob
import importlib.util
import os
import sys

import numpy as np
import scipy.sparse as sp

_ERRORS = {-1: "input inconsistent", -2: "not enough memory", -3: "reordering problem",
           -4: "zero pivot (matrix not positive definite / singular)", -5: "internal error",
           -6: "preordering failed", -7: "diagonal matrix is singular", -8: "32-bit overflow",
           -9: "not enough memory for OOC", -10: "error opening OOC files", -11: "OOC read/write"}


def available() -> bool:
    """True when the optional ``pypardiso`` (and with it MKL) is installed."""
    return importlib.util.find_spec("pypardiso") is not None


def _mkl_rt() -> str:
    """Path of MKL's ``mkl_rt``: ``PYPARDISO_MKL_RT`` if set, else the ``lib`` folder of this
    environment (where the ``mkl`` wheel that ``pypardiso`` depends on puts it), else
    ``pypardiso``'s own search. Importing ``pypardiso`` runs that search at import time
    (``find_library`` subprocesses and a recursive glob of the whole environment, 0.25 s
    here), which is why neither :func:`available` nor the usual path import it."""
    path = os.environ.get("PYPARDISO_MKL_RT")
    if path:
        return path
    found = sorted(glob.glob(os.path.join(sys.prefix, "lib*", "libmkl_rt.so*"))
                   + glob.glob(os.path.join(sys.prefix, "lib*", "mkl_rt*.dll")), key=len)
    if found:
        return found[0]
    import pypardiso

    return pypardiso.PyPardisoSolver().libmkl._name      # pypardiso's own search


def set_threads(count: int) -> None:
    """MKL's (and with it PARDISO's) threads in this process (``MKL_Set_Num_Threads``)."""
    fn = ctypes.CDLL(_mkl_rt()).MKL_Set_Num_Threads
    fn.restype, fn.argtypes = None, [ctypes.c_int]
    fn(int(count))


def _library():
    f = ctypes.CDLL(_mkl_rt()).pardiso    # own handle: pypardiso's argtypes untouched
    i32p = ctypes.POINTER(ctypes.c_int32)
    f.argtypes = [ctypes.POINTER(ctypes.c_int64), i32p, i32p, i32p, i32p, i32p, ctypes.c_void_p,
                  i32p, i32p, i32p, i32p, i32p, i32p, ctypes.c_void_p, ctypes.c_void_p, i32p]
    f.restype = None
    return f


class PardisoFactor:
    """Factorization of a symmetric sparse matrix ``A``: CSR/CSC (full or upper triangle given;
    only the upper triangle is read) or BSR (its upper block triangle with whole diagonal
    blocks, as :func:`synchrofem.fe.eigen.upper_shifted` builds it). ``solve(b)`` for b of
    shape (n,) or (n, k).

    ``ordering``: ``iparm[1]`` (2 = METIS nested dissection, 3 = its OpenMP version).
    After the factorization: ``factor_nnz`` (entries of L), ``peak_memory_kb`` (PARDISO's own
    peak, ``max(iparm[14], iparm[15] + iparm[16])``), ``perturbed_pivots``,
    ``negative_eigenvalues`` (inertia of ``A``; ``mtype=-2`` only), ``block`` (1 = CSR)."""

    def __init__(self, A: sp.spmatrix, mtype: int = 2, *, ordering: int = 2, perm=None):
        if mtype not in (2, -2):
            raise ValueError("mtype must be 2 (SPD) or -2 (symmetric indefinite)")
        if sp.isspmatrix_bsr(A):
            b = A.blocksize[0]
            if A.blocksize[1] != b:
                raise ValueError("BSR blocks must be square")
            U = A
            rows = np.repeat(np.arange(A.shape[0] // b), np.diff(U.indptr))
            if np.any(U.indices < rows):
                raise ValueError("BSR input must be the upper block triangle")
            if not U.has_sorted_indices:
                U = U.sorted_indices()
            data = U.data.reshape(-1)
        else:
            b = 1
            U = sp.triu(A, format="csr") if not _is_upper(A) else sp.csr_matrix(A)
            U.sum_duplicates()
            U.sort_indices()
            data = U.data
        n = U.shape[0]
        if np.any(np.diff(U.indptr) == 0):
            raise ValueError("matrix has an empty row (no diagonal entry)")
        self.n, self.mtype, self.block = n, mtype, b
        self._data = np.ascontiguousarray(data, dtype=np.float64)
        self._ia = np.ascontiguousarray(U.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(U.indices, dtype=np.int32)
        del U, data
        self._perm = None if perm is None else np.ascontiguousarray(perm, dtype=np.int32)
        self._pt = np.zeros(64, dtype=np.int64)
        self.iparm = np.zeros(64, dtype=np.int32)
        ip = self.iparm
        ip[0] = 1            # iparm supplied
        ip[1] = ordering     # 2: METIS nested dissection
        ip[4] = 0 if perm is None else 1     # user fill-in reducing permutation
        ip[7] = 0 if mtype == 2 else 2       # iterative refinement steps
        ip[9] = 13 if mtype == 2 else 8      # pivot perturbation 1e-13 / 1e-8
        ip[17] = -1          # report nnz of the factor
        ip[26] = 0           # no matrix checker (checked here once)
        ip[34] = 1           # zero-based indices
        ip[36] = 0 if b == 1 else b          # CSR, or BSR with b x b blocks
        self._f = _library()
        self._call(11)
        self._call(22)
        self.factor_nnz = int(ip[17]) * b * b
        self.peak_memory_kb = int(max(ip[14], ip[15] + ip[16]))
        self.perturbed_pivots = int(ip[13])
        self.negative_eigenvalues = int(ip[22]) if mtype == -2 else 0

    def _call(self, phase: int, b=None, x=None, nrhs: int = 1):
        err = ctypes.c_int32(0)
        i32 = ctypes.c_int32
        nul = ctypes.c_void_p(0)
        self._f(self._pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)), ctypes.byref(i32(1)),
                ctypes.byref(i32(1)), ctypes.byref(i32(self.mtype)), ctypes.byref(i32(phase)),
                ctypes.byref(i32(self.n // self.block)),
                self._data.ctypes.data_as(ctypes.c_void_p),
                self._ia.ctypes.data_as(ctypes.POINTER(i32)),
                self._ja.ctypes.data_as(ctypes.POINTER(i32)),
                None if self._perm is None else self._perm.ctypes.data_as(ctypes.POINTER(i32)),
                ctypes.byref(i32(nrhs)),
                self.iparm.ctypes.data_as(ctypes.POINTER(i32)), ctypes.byref(i32(0)),
                nul if b is None else b.ctypes.data_as(ctypes.c_void_p),
                nul if x is None else x.ctypes.data_as(ctypes.c_void_p), ctypes.byref(err))
        if err.value != 0:
            raise RuntimeError(f"PARDISO phase {phase} failed: error {err.value} "
                               f"({_ERRORS.get(err.value, 'unknown')})")

    def solve(self, b) -> np.ndarray:
        b = np.asarray(b, dtype=np.float64)
        if b.shape[0] != self.n:
            raise ValueError(f"right-hand side has {b.shape[0]} rows, matrix {self.n}")
        if self._pt is None:
            raise RuntimeError("factorization was freed")
        bf = np.asfortranarray(b.reshape(self.n, -1))
        x = np.empty_like(bf, order="F")
        self._call(33, bf, x, nrhs=bf.shape[1])
        return x.reshape(b.shape) if b.ndim == 1 else x

    def free(self) -> None:
        if getattr(self, "_pt", None) is not None and self._pt.any():
            self._call(-1)
        self._pt = None

    def __del__(self):  # pragma: no cover - depends on the garbage collector
        try:
            self.free()
        except Exception:
            pass


def _is_upper(A) -> bool:
    A = sp.coo_matrix(A) if not sp.isspmatrix_csr(A) else A
    if sp.isspmatrix_csr(A):
        rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
        return bool(np.all(A.indices >= rows))
    return bool(np.all(A.col >= A.row))
