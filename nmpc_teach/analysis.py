"""Linear analysis of any :class:`~nmpc_teach.LinearModel` under the paper's unconstrained MPC.

With no active constraint, the QP (7) has a closed-form solution: ``ΔU`` is a linear map of
the reference ``Υ`` and of ``CΨ`` of eq. (6), which is itself linear in ``x(k)`` and
``u(k−1)`` for a linear model. Applying its first element gives a linear state feedback
(:func:`unconstrained_gain`), a linear closed loop (:func:`closed_loop_matrix`) and its
spectral radius (:func:`closed_loop_radius`): below 1 the loop is locally stable, close to
1 it is slow. :func:`transmission_zeros` finds the model's finite zeros, which an
unconstrained MPC with a short horizon and a small ``R`` cancels.

Applied to a nonlinear model's Jacobian (e.g.
:func:`~nmpc_teach.examples.robot.linearized_robot`), this is the local behaviour of the
closed loop near that point.
"""

from __future__ import annotations

import numpy as np

from .predictor import check_horizons, predict
from .qp import quadratic_terms
from .settings import weight_matrix

__all__ = ["transmission_zeros", "unconstrained_gain", "closed_loop_matrix", "spectral_radius",
           "closed_loop_radius"]


def transmission_zeros(system, B=None, C=None):
    """The finite transmission zeros of a square system ``(A, B, C, 0)``: the one definition.

    The values ``z`` at which the Rosenbrock matrix ``[[zI − A, −B], [C, 0]]`` loses rank,
    computed as the finite generalised eigenvalues of the pencil
    ``([[A, B], [C, 0]], [[I, 0], [0, 0]])`` (the sign of the ``C`` block does not move
    them). The same for a discrete model (zeros ``z``) and for a continuous linearisation
    (zeros ``s``: :func:`nmpc_teach.examples.quadruple_tank.linearization` passes ``A, B, C``).

    Parameters
    ----------
    system : LinearModel or array_like (n, n)
        A linear model (its ``A``, ``B``, ``C``), or the state matrix ``A`` with ``B`` and ``C``.
    B : array_like (n,) or (n, p), optional
        The input matrix (with ``system = A``).
    C : array_like (n,) or (p, n), optional
        The output matrix, as many outputs as inputs (with ``system = A``).

    Returns
    -------
    ndarray of complex
        The finite zeros (eigenvalues above 1e12 in modulus are the pencil's infinite ones,
        dropped), sorted by real part, then imaginary part (:func:`numpy.sort_complex`).

    Raises
    ------
    ValueError
        If only one of ``B``, ``C`` is given, or the shapes do not make a square system
        (``A`` (n, n), ``B`` (n, p), ``C`` (p, n)).

    Examples
    --------
    The double integrator sampled with a zero-order hold has its zero at −1:

    >>> import nmpc_teach as nt
    >>> m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    >>> transmission_zeros(m).real.round(6)
    array([-1.])
    """
    from scipy.linalg import eigvals   # here: scipy.linalg is not loaded with the package

    if (B is None) != (C is None):
        raise ValueError("give a LinearModel alone, or A with both B and C")
    if B is None:
        A, B, C = system.A, system.B, system.C
    else:
        A = system
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    C = np.asarray(C, dtype=float).reshape(-1, n)
    p = B.shape[1]
    if A.shape != (n, n) or C.shape != (p, n):
        raise ValueError(f"need A (n, n), B (n, p), C (p, n) with as many outputs as inputs; got "
                         f"A {A.shape}, B {B.shape}, C {C.shape}")
    M = np.block([[A, B], [C, np.zeros((p, p))]])
    E = np.block([[np.eye(n), np.zeros((n, p))], [np.zeros((p, n + p))]])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = eigvals(M, E)
    return np.sort_complex(z[np.isfinite(z) & (np.abs(z) < 1e12)])


def unconstrained_gain(model, Hp, Hu, Q, R):
    """The unconstrained solution of the QP (7) as a law ``Δu(k) = k_r'Υ − k_x'x − k_u u(k−1)``.

    Setting the gradient of (7) to zero gives
    ``ΔU = (Ω'C'QCΩ + R)^{-1} Ω'C'Q (Υ − CΨ)`` (``P⁻¹ G (Υ − CΨ)`` with ``P``, ``G`` of
    :func:`nmpc_teach.qp.quadratic_terms`), with Ψ, Ω of eq. (5) and ``CΨ`` of eq. (6)
    linear in ``x(k)`` and ``u(k−1)``; its first row is the law applied (receding horizon).

    Parameters
    ----------
    model : LinearModel
        The prediction model (for it, Ψ and Ω of eq. 5 are exact).
    Hp, Hu : int
        Prediction and control horizons.
    Q : float or array_like
        Output weight of eq. (7) (scalar, diagonal or ``Hp x Hp``).
    R : float or array_like
        Input-rate weight of eq. (7) (scalar, diagonal or ``Hu x Hu``).

    Returns
    -------
    k_r : ndarray (Hp,)
        The gain on the reference Υ (first row of the solution map).
    k_x : ndarray (m,)
        The gain on the state ``x(k)``.
    k_u : float
        The gain on ``u(k−1)``.
    """
    Hp, Hu = check_horizons(Hp, Hu)
    Qm, Rm = weight_matrix(Q, Hp, "Q"), weight_matrix(R, Hu, "R")
    p0 = predict(model, np.zeros(model.m), 0.0, Hp, Hu)
    P, G = quadratic_terms(2.0 * Qm, 2.0 * Rm, p0.COmega)         # eq. (7): the one Hessian
    K = np.linalg.solve(P, G)[0]
    Px = np.column_stack([predict(model, e, 0.0, Hp, Hu).CPsi for e in np.eye(model.m)])
    Pu = predict(model, np.zeros(model.m), 1.0, Hp, Hu).CPsi
    return K, K @ Px, float(K @ Pu)


def closed_loop_matrix(model, Hp, Hu, Q, R):
    """The closed-loop matrix of ``[x; u(k−1)]`` under the unconstrained MPC (7) of a LinearModel.

    With Υ = 0 and the law of :func:`unconstrained_gain`,
    ``[x(k+1); u(k)] = A_cl [x(k); u(k−1)]``.

    Parameters
    ----------
    model : LinearModel
        Prediction model and plant.
    Hp, Hu : int
        Prediction and control horizons.
    Q, R : float or array_like
        The weights of eq. (7).

    Returns
    -------
    ndarray (m+1, m+1)
        ``A_cl``.
    """
    _, kx, ku = unconstrained_gain(model, Hp, Hu, Q, R)
    m = model.m
    A, B = model.A, model.B
    Acl = np.zeros((m + 1, m + 1))
    Acl[:m, :m] = A - np.outer(B, kx)
    Acl[:m, m] = B * (1.0 - ku)
    Acl[m, :m] = -kx
    Acl[m, m] = 1.0 - ku
    return Acl


def spectral_radius(matrix):
    """The largest eigenvalue modulus of a square matrix.

    Parameters
    ----------
    matrix : array_like, shape (n, n)
        A square matrix (e.g. :func:`closed_loop_matrix`).

    Returns
    -------
    float
        ``max |λ_i|``.

    Examples
    --------
    >>> spectral_radius([[0.5, 1.0], [0.0, -0.9]])
    0.9
    """
    M = np.atleast_2d(np.asarray(matrix, dtype=float))
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"matrix must be square, got shape {np.shape(matrix)}")
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def closed_loop_radius(model, Hp, Hu, Q, R):
    """The spectral radius of a LinearModel's loop under the unconstrained MPC (7).

    Below 1: the unconstrained loop is stable; close to 1: its slowest mode decays with
    the time constant ``ts / (1 − ρ)``; above 1: unstable.

    Parameters
    ----------
    model, Hp, Hu, Q, R : LinearModel, int, int, float or array_like, float or array_like
        As for :func:`closed_loop_matrix`: the model (prediction model and plant), the
        horizons and the weights of eq. (7).

    Returns
    -------
    float
        :func:`spectral_radius` of :func:`closed_loop_matrix`.
    """
    return spectral_radius(closed_loop_matrix(model, Hp, Hu, Q, R))
