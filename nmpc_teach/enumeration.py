"""An exact solver for small QPs: every active set tried (notebook 02, the tests' oracle).

``min ½z'Pz + q'z`` s.t. ``Az ≤ b`` has, for a positive definite ``P``, one minimiser, and
it is the solution of the KKT system of some set of active rows with non-negative
multipliers. :func:`solve_qp_enumeration` tries the sets by size and returns the first KKT
point: exact (no tolerance but the feasibility test's), and exponential in the number of
rows — a check for the QP of :func:`nmpc_teach.qp.qp_matrices` at small horizons, not a
solver for the loop (:class:`nmpc_teach.controllers.fastqp.FastQP` is).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from ._checks import as_int, as_real

__all__ = ["solve_qp_enumeration"]


def solve_qp_enumeration(P, q, A, b, tol=1e-9, max_active=None):
    """Solve ``min ½z'Pz + q'z`` s.t. ``Az ≤ b`` exactly by trying every active set.

    For each set W of at most ``max_active`` rows (default: the number of unknowns) with
    linearly independent rows it solves the KKT system with the rows of W as equalities
    and keeps the candidate that is primal feasible with non-negative multipliers. The cost
    grows combinatorially: use it only on small problems (Hu ≤ 3 or so). P must be positive
    definite.

    Parameters
    ----------
    P : ndarray (n, n)
        The Hessian, symmetric positive definite.
    q : ndarray (n,)
        The linear term.
    A : ndarray (r, n)
        The inequality rows.
    b : ndarray (r,)
        Their right-hand sides.
    tol : float
        Feasibility and multiplier tolerance.
    max_active : int, optional
        The largest active set tried (default: ``n``).

    Returns
    -------
    z : ndarray (n,) or None
        The minimiser, or None when no active set gives a KKT point (infeasible).
    active : tuple of int
        The active rows.

    Raises
    ------
    ValueError
        If ``q`` is not a non-empty vector, ``P`` not ``(n, n)``, ``A`` not ``(r, n)``,
        ``b`` not ``(r,)``, any entry NaN or infinite (drop a row with an infinite bound
        instead), ``tol`` negative or ``max_active`` not an integer ≥ 0.
    """
    P, q, A, b = _enumeration_arrays(P, q, A, b)
    tol = as_real(tol, "tol", minimum=0.0)
    if max_active is not None:
        max_active = as_int(max_active, "max_active", minimum=0)
    n, r = q.size, b.size
    scale = 1.0 + np.abs(b).max(initial=0.0)
    for k in range(0, min(r, n if max_active is None else max_active) + 1):
        for W in combinations(range(r), k):
            W = list(W)
            Aw = A[W]
            if k and np.linalg.matrix_rank(Aw) < k:     # dependent rows (both sides of one bound)
                continue
            K = np.block([[P, Aw.T], [Aw, np.zeros((k, k))]])
            rhs = np.concatenate([-q, b[W]])
            try:
                sol = np.linalg.solve(K, rhs)
            except np.linalg.LinAlgError:
                continue
            z, lam = sol[:n], sol[n:]
            if (np.all(A @ z <= b + tol * scale)
                    and np.all(lam >= -tol * (1 + np.abs(lam).max(initial=0)))):
                return z, tuple(W)
    return None, ()


def _enumeration_arrays(P, q, A, b):
    """The arrays of :func:`solve_qp_enumeration` as floats of consistent shapes, finite."""
    arrays = {}
    for name, v in (("P", P), ("q", q), ("A", A), ("b", b)):
        try:
            arrays[name] = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be an array of numbers, got {v!r}") from None
    P, q, A, b = (arrays[k] for k in "PqAb")
    if q.ndim != 1 or q.size == 0:
        raise ValueError(f"q must be a non-empty vector (n,), got shape {q.shape}")
    n = q.size
    if P.shape != (n, n):
        raise ValueError(f"P must have shape ({n}, {n}) to match q, got {P.shape}")
    if b.ndim != 1:
        raise ValueError(f"b must be a vector (r,), got shape {b.shape}")
    if A.size == 0 and b.size == 0:
        A = A.reshape(0, n)
    if A.shape != (b.size, n):
        raise ValueError(f"A must have shape ({b.size}, {n}) to match b and q, got {A.shape}")
    for name, v in (("P", P), ("q", q), ("A", A), ("b", b)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} must be finite, got {v!r}")
    return P, q, A, b
