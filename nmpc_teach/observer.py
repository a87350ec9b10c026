"""Section III: the Newton observer of Moraal and Grizzle (eq. 12-13).

The observer keeps the last ``N`` measured outputs and the ``N − 1`` inputs between
them. With ``x0 = x(k−N+1)`` the unknown, eq. (12) stacks

.. math:: Y_N = [y(k−N+1), …, y(k)]' = H(x0, U_{N−1})
          = [h(x0),\\; h(F(x0, u_0)),\\; …,\\; h(F(…F(x0, u_0)…, u_{N−2}))]',

where ``F`` is one step of the model and ``u_j = u(k−N+1+j)``. Eq. (13) solves
``Y_N − H(x0) = 0`` by Newton steps

.. math:: x0^{i+1} = x0^i + [∂H/∂x(x0^i)]^{+} (Y_N − H(x0^i)),

with the inverse for ``N = m`` and the pseudo-inverse for ``N > m`` (both computed here
as one least-squares solve, which also survives a singular Jacobian). The estimate of the
current state is then ``x̂(k) = F(…F(x̂0, u_0)…, u_{N−2})``: the model run forward
over the window. (The paper writes this with ``F^{-1}`` because its ``F^{x,u}(j)`` is
defined as the map from time ``j + 1`` back to ``j``; the operation is the forward run.)

The Jacobian of ``H`` is built by the chain rule,
``∂H_j/∂x0 = Dh(x_j) Φ_j`` with ``Φ_0 = I`` and ``Φ_{j+1} = A_j Φ_j``, where
``A_j = ∂F/∂x (x_j, u_j)`` comes from :meth:`nmpc_teach.Model.jacobian` (analytic when
the model was given its Jacobian, central finite differences otherwise) and ``Dh`` is
``C`` for the default output ``y = C x`` (an ``output_jacobian`` callable or central
finite differences for a general ``y = h(x)``). ``jacobian="finite-difference"`` instead
differentiates the whole ``H`` by central differences, for comparison.

Start-up: ``update`` returns ``None`` until ``N`` outputs are stored, that is for the
first ``N − 1`` calls; :func:`nmpc_teach.simulate` then holds the input
``u(k) = u(k−1)`` (status ``"observer-startup"``). The input passed with the very first
output, ``u(−1)``, precedes the window and is not used.

Several outputs and inputs: a model with ``C`` of shape ``(ny, m)`` gives ``p = ny``
outputs per sample (``Y_N`` stacks them time-major), and with ``nu`` inputs each ``u_j``
is an array of ``nu`` (``update(y, u_prev)`` takes ``u_prev`` of shape ``(nu,)``).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from ._checks import all_finite, as_bool, as_input, as_int, as_real, as_scalar, as_state
from .models import Model

__all__ = ["NewtonObserver", "ObserverRecord", "run_observer", "observability_jacobian"]

JACOBIANS = ("chain", "finite-difference")


@dataclass(frozen=True)
class ObserverRecord:
    """What one :meth:`NewtonObserver.update` after start-up did.

    Attributes
    ----------
    residual : float
        ``‖Y_N − H(x̂0)‖_2`` at the returned estimate (after the last Newton step).
    residuals : tuple of float
        The residual before each Newton step and after the last one
        (length ``iterations_done + 1``): the convergence per iteration.
    condition : float
        The 2-norm condition number of ``∂H/∂x`` used in the last Newton step
        (``inf`` when it is singular).
    rank : int
        Its numerical rank (``m`` when full).
    status : str
        ``"ok"``; ``"converged"`` when the residual fell below ``tol`` before the last
        iteration; ``"singular"`` when a Jacobian was rank deficient (the step was then
        the minimum-norm least-squares step); ``"diverged"`` when a step produced a
        non-finite state (the last finite iterate is kept).
    iterations : int
        Newton steps taken.
    """

    residual: float
    residuals: tuple
    condition: float
    rank: int
    status: str
    iterations: int


_GELSD_WORK = {}


def _lstsq(J, r, rcond):
    """The minimum-norm least-squares solution of ``J s = r`` and ``J``'s singular values.

    The same LAPACK routine (``dgelsd``, SVD based) as :func:`numpy.linalg.lstsq`, with
    the same default cut-off (``eps · max(J.shape)``), called directly with a workspace
    size cached per shape: numpy's wrapper costs more than the 4 x 4 solve itself.

    Returns
    -------
    step : ndarray (n,)
    rank : int
    sv : ndarray (min(J.shape),)
        The singular values, largest first.
    """
    M, n = J.shape
    if rcond is None:
        rcond = np.finfo(float).eps * max(M, n)
    work = _GELSD_WORK.get((M, n))
    if work is None:
        lwork, iwork, info = lapack.dgelsd_lwork(M, n, 1, float(rcond))
        work = _GELSD_WORK[(M, n)] = (int(lwork), int(iwork)) if info == 0 else ()
    if not work:                                      # pragma: no cover - LAPACK refused
        step, _, rank, sv = np.linalg.lstsq(J, r, rcond=rcond)
        return step, int(rank), sv
    rhs = r if M >= n else np.concatenate([r, np.zeros(n - M)])
    x, sv, rank, info = lapack.dgelsd(J, rhs, work[0], work[1], float(rcond))
    if info != 0:                                     # the SVD did not converge
        step, _, rank, sv = np.linalg.lstsq(J, r, rcond=rcond)
        return step, int(rank), sv
    return x[:n], int(rank), sv


def _as_guess(value, m):
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    return as_state(arr, m, "initial_guess")


class NewtonObserver:
    """The Newton observer of Section III (eq. 12-13).

    Parameters
    ----------
    model : Model
        The model whose step ``F`` defines ``H`` in eq. (12).
    N : int, optional
        The number of stored outputs (window length). Default: the smallest ``N`` with
        ``N p ≥ m`` (``N = m`` for one output, the paper's choice). ``N p > m`` makes the
        Newton step a least-squares (pseudo-inverse) step.
    iterations : int
        Newton steps per update (the paper: 2).
    initial_guess : float or array_like (m,)
        The Newton start ``x̂^1(k−N+1)`` (the paper: 0.1 for every state, every update).
    warm_start : bool
        False (the paper): start every update from ``initial_guess``. True: start from
        the previous update's estimate of ``x(k−N+1)`` (its window run one step on).
    output : callable, optional
        A general output map ``h(x) -> float or array (p,)``. Default: ``y = model.C x``.
    output_jacobian : callable, optional
        ``Dh(x) -> array (p, m)``; default ``C`` for the linear output, else central
        finite differences of ``output``.
    jacobian : {"chain", "finite-difference"}
        How ``∂H/∂x`` is computed: the chain rule through ``model.jacobian`` (analytic
        when the model has one), or central differences of the whole ``H``.
    tol : float
        Stop iterating once the residual is below ``tol`` (0: always take
        ``iterations`` steps, as the paper does).
    rcond : float, optional
        Relative singular-value cut-off of the least-squares step (numpy's default when
        None); singular values below ``rcond · σ_max`` count as zero.
    fd_step : float
        Relative step of the finite differences.

    Attributes
    ----------
    history : list of ObserverRecord
        One record per update after start-up.
    trajectory : ndarray (N, m) or None
        The latest estimates of ``x(k−N+1) … x(k)``.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> obs = nt.NewtonObserver(model, iterations=1)
    >>> x = np.array([1.0, -2.0])
    >>> obs.update(model.output(x), 0.0) is None          # start-up: one output stored
    True
    >>> x = model.step(x, 0.5)
    >>> np.allclose(obs.update(model.output(x), 0.5), x)  # linear: one step is exact
    True
    """

    def __init__(self, model: Model, N=None, iterations=2, initial_guess=0.1, warm_start=False,
                 output=None, output_jacobian=None, jacobian="chain", tol=0.0, rcond=None,
                 fd_step=1e-6):
        if not isinstance(model, Model):
            raise ValueError(f"model must be an nmpc_teach.Model, got {type(model).__name__}")
        self.model = model
        m = model.m
        self._nu = model.nu
        self._C2 = model.C if model.ny > 1 else None      # (ny, m) with several outputs
        if output is not None and not callable(output):
            raise ValueError(f"output must be a callable h(x), got {output!r}")
        if output_jacobian is not None and not callable(output_jacobian):
            raise ValueError(f"output_jacobian must be a callable Dh(x), got {output_jacobian!r}")
        self._h = output
        self._dh = output_jacobian
        self.fd_step = as_real(fd_step, "fd_step", positive=True)
        h0 = np.asarray(self.h(np.zeros(m)), dtype=float)
        self.p = int(h0.size)
        if self.p < 1 or not all_finite(h0):
            raise ValueError(f"output(x) must return one or more finite numbers; at x = 0 it "
                             f"returned {h0!r}")
        if N is None:
            N = -(-m // self.p)
        N = as_int(N, "N", minimum=1)
        if N * self.p < m:
            raise ValueError(f"N={N} windows give {N * self.p} equations for m={m} unknowns; "
                             f"N must be at least {-(-m // self.p)}")
        self.N = N
        self.iterations = as_int(iterations, "iterations", minimum=0)
        self.initial_guess = _as_guess(initial_guess, m)
        self.warm_start = as_bool(warm_start, "warm_start")
        if jacobian not in JACOBIANS:
            raise ValueError(f"jacobian must be one of {JACOBIANS}, got {jacobian!r}")
        self.jacobian_method = jacobian
        self.tol = as_real(tol, "tol", minimum=0.0)
        if rcond is not None:
            as_real(rcond, "rcond", minimum=0.0)
        self.rcond = rcond
        self._eye = np.eye(m)
        self.reset()

    # -- state of the observer ------------------------------------------------------------
    def reset(self):
        """Forget every stored output, input, estimate and record."""
        self._ys = deque(maxlen=self.N)
        self._us = deque(maxlen=max(self.N - 1, 0))
        self.history = []
        self.trajectory = None

    @property
    def ready(self):
        """True once ``N`` outputs are stored."""
        return len(self._ys) == self.N

    @property
    def residuals(self):
        """Residual per update, as an array."""
        return np.array([r.residual for r in self.history])

    @property
    def conditions(self):
        """Jacobian condition number per update, as an array."""
        return np.array([r.condition for r in self.history])

    @property
    def statuses(self):
        """Status per update, as an array of str."""
        return np.array([r.status for r in self.history], dtype=object)

    # -- eq. (12) ---------------------------------------------------------------------------
    def h(self, x):
        """The output map ``h(x)`` of Section III as an array of length ``p``.

        Parameters
        ----------
        x : array_like (m,)
            A state.

        Returns
        -------
        ndarray (p,)
            ``[C x]`` for the default linear output, else ``output(x)``.

        Raises
        ------
        ValueError
            If ``x`` is not ``m`` finite numbers.
        """
        return self._hx(as_state(x, self.model.m, "x"))

    def _hx(self, x):
        """:meth:`h` on a checked float state (the per-update path)."""
        if self._h is None:
            return np.array([self.model.C @ x]) if self._C2 is None else self._C2 @ x
        return np.asarray(self._h(x), dtype=float).reshape(-1)

    def dh(self, x):
        """``∂h/∂x`` at ``x`` (``p x m``): ``C``, the given ``output_jacobian``, or central
        finite differences.

        Parameters
        ----------
        x : array_like (m,)
            A state.

        Returns
        -------
        ndarray (p, m)
            The ``Dh(x_j)`` of the chain rule for ``∂H/∂x0`` (see the module docstring).

        Raises
        ------
        ValueError
            If ``x`` is not ``m`` finite numbers.
        """
        return self._dhx(as_state(x, self.model.m, "x"))

    def _dhx(self, x):
        """:meth:`dh` on a checked float state (the per-update path)."""
        m = self.model.m
        if self._h is None:
            return self.model.C.reshape(-1, m)
        if self._dh is not None:
            return np.asarray(self._dh(x), dtype=float).reshape(self.p, m)
        return self._central_differences(self._hx, x, self.p)

    def _central_differences(self, fun, x, rows):
        """``∂fun/∂x`` (``rows x m``) by central differences with relative steps ``fd_step``."""
        m = x.size
        D = np.empty((rows, m))
        for j in range(m):
            e = np.zeros(m)
            e[j] = self.fd_step * max(1.0, abs(x[j]))
            D[:, j] = (fun(x + e) - fun(x - e)) / (2 * e[j])
        return D

    def window(self, x0, inputs):
        """Run the model over the window: the states ``x(k−N+1) … x(k)`` (``N x m``).

        This is the forward run that turns the Newton estimate of ``x(k−N+1)`` into
        ``x̂(k)`` (the last equation of Section III).

        Parameters
        ----------
        x0 : array_like (m,)
            The state ``x(k−N+1)`` at the start of the window.
        inputs : sequence of float
            ``U_{N−1} = u(k−N+1) … u(k−1)``.

        Returns
        -------
        ndarray (len(inputs)+1, m)
            The states along the window, ``x0`` first.

        Raises
        ------
        ValueError
            If ``x0`` is not ``m`` finite numbers or ``inputs`` not ``N − 1`` finite numbers.
        """
        return self._window(*self._check_window(x0, inputs))

    def _propagate(self, x0, inputs, sensitivities=False):
        """The model run over the window from ``x0``: the one forward pass that
        :meth:`window`, :meth:`H`, :meth:`jacobian_H` and the Newton step (13) all use.

        Returns ``(xs, Phis)``: the states ``x_j`` (``N x m``, ``x0`` first) and, with
        ``sensitivities``, ``Φ_j = ∂x_j/∂x0`` (``N x m x m``, by the chain rule
        ``Φ_{j+1} = A_j Φ_j`` with ``A_j = ∂f/∂x`` at ``x_j, u_j``), else None.
        """
        model = self.model
        n = len(inputs) + 1
        xs = np.empty((n, model.m))
        xs[0] = x0
        step = model.step
        if not sensitivities:
            for j, u in enumerate(inputs):
                xs[j + 1] = step(xs[j], u)
            return xs, None
        jacobian = model.jacobian
        Phis = np.empty((n, model.m, model.m))
        Phis[0] = self._eye
        for j, u in enumerate(inputs):
            x = xs[j]
            A, _ = jacobian(x, u)
            np.matmul(A, Phis[j], out=Phis[j + 1])
            xs[j + 1] = step(x, u)
        return xs, Phis

    def _outputs(self, xs):
        """``H`` of eq. (12) from the window's states: ``[h(x_j)]_j`` stacked."""
        if self._h is None:
            return xs @ self.model.C if self._C2 is None else (xs @ self._C2.T).reshape(-1)
        return np.concatenate([self._hx(x) for x in xs])

    def _window(self, x0, inputs):
        """:meth:`window` on checked arguments (the per-update path)."""
        return self._propagate(x0, inputs)[0]

    def _check_window(self, x0, inputs):
        """``(x0, inputs)`` of the public window methods as a float state (m,) and a list of
        ``N − 1`` finite floats; ValueError naming ``x0`` or ``inputs`` otherwise."""
        x0 = as_state(x0, self.model.m, "x0")
        try:
            arr = np.asarray(inputs, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"inputs must be N-1={self.N - 1} finite numbers, "
                             f"got {inputs!r}") from None
        if arr.size != (self.N - 1) * self._nu or not all_finite(arr):
            raise ValueError(f"inputs must be N-1={self.N - 1} finite numbers "
                             f"(u(k-N+1) ... u(k-1)), "
                             f"got {arr.size}: {inputs!r}"
                             + (f" ({self._nu} per input)" if self._nu > 1 else ""))
        return x0, arr.tolist() if self._nu == 1 else list(arr.reshape(-1, self._nu))

    def H(self, x0, inputs):
        """``H(x0, U_{N−1})`` of eq. (12): the stacked outputs along the window.

        Parameters
        ----------
        x0 : array_like (m,)
            The state ``x(k−N+1)`` at the start of the window.
        inputs : sequence of float
            ``U_{N−1} = u(k−N+1) … u(k−1)``.

        Returns
        -------
        ndarray ((len(inputs)+1)·p,)
            ``[h(x(k−N+1)), …, h(x(k))]``, to be compared with ``Y_N``.

        Raises
        ------
        ValueError
            If ``x0`` is not ``m`` finite numbers or ``inputs`` not ``N − 1`` finite numbers.
        """
        return self._H(*self._check_window(x0, inputs))

    def _H(self, x0, inputs):
        return self._outputs(self._propagate(x0, inputs)[0])

    def jacobian_H(self, x0, inputs):
        """``∂H/∂x0`` (``N p x m``), by the chain rule or by finite differences.

        Parameters
        ----------
        x0 : array_like (m,)
            The state ``x(k−N+1)`` at the start of the window.
        inputs : sequence of float
            ``u(k−N+1) … u(k−1)``.

        Returns
        -------
        ndarray ((len(inputs)+1)·p, m)
            The Jacobian inverted (pseudo-inverted) in eq. (13).

        Raises
        ------
        ValueError
            If ``x0`` is not ``m`` finite numbers or ``inputs`` not ``N − 1`` finite numbers.
        """
        x0, inputs = self._check_window(x0, inputs)
        if self.jacobian_method == "finite-difference":
            return self._jacobian_fd(x0, inputs)
        return self._evaluate(x0, inputs, True)[2]       # the chain rule, as Newton uses it

    def _jacobian_fd(self, x0, inputs):
        """``∂H/∂x0`` by central differences of the whole ``H``, on checked arguments."""
        return self._central_differences(lambda z: self._H(z, inputs), x0,
                                         (len(inputs) + 1) * self.p)

    # -- eq. (13) ---------------------------------------------------------------------------
    def _evaluate(self, x0, inputs, with_jacobian):
        """One pass over the window: ``(H(x0), states, ∂H/∂x0 or None)``."""
        chain = with_jacobian and self.jacobian_method == "chain"
        xs, Phis = self._propagate(x0, inputs, sensitivities=chain)
        Hv = self._outputs(xs)
        if not with_jacobian:
            return Hv, xs, None
        if not chain:
            return Hv, xs, self._jacobian_fd(x0, inputs)
        if self._h is None:
            if self._C2 is not None:
                return Hv, xs, (self._C2 @ Phis).reshape(-1, self.model.m)
            return Hv, xs, self.model.C @ Phis
        return Hv, xs, np.vstack([self._dhx(x) @ Phi for x, Phi in zip(xs, Phis)])

    def solve(self, Y, inputs, guess, return_states=False):
        """Newton's method (13) on ``Y − H(x0, inputs) = 0`` from ``guess``.

        Parameters
        ----------
        Y : array_like (N p,)
            The stacked outputs ``Y_N``.
        inputs : array_like (N − 1,)
            ``u(k−N+1) … u(k−1)``.
        guess : array_like (m,)
            The start ``x̂^1(k−N+1)``.
        return_states : bool
            Also return the window's states ``x̂(k−N+1) … x̂(k)`` (N x m).

        Returns
        -------
        x0 : ndarray (m,)
            The estimate of ``x(k−N+1)``.
        record : ObserverRecord
            Residuals, condition number, rank and status of the iteration.
        states : ndarray (N, m), only with ``return_states``
            The model run over the window from ``x0``; the last row is ``x̂(k)``.
        """
        Y = np.asarray(Y, dtype=float).reshape(-1)
        if self._nu > 1:
            inputs = list(np.asarray(inputs, dtype=float).reshape(-1, self._nu))
            if not all(all_finite(u) for u in inputs):
                raise ValueError(f"inputs must be finite, got {inputs!r}")
            inputs_ok = True
        else:
            inputs = [float(u) for u in np.asarray(inputs, dtype=float).reshape(-1)]
            inputs_ok = False
        n = (len(inputs) + 1) * self.p
        if Y.size != n or not all_finite(Y):
            raise ValueError(f"Y must hold (len(inputs)+1)·p = {n} finite outputs, "
                             f"got {Y.size}: {Y!r}")
        if not inputs_ok and not all(map(math.isfinite, inputs)):
            raise ValueError(f"inputs must be finite, got {inputs!r}")
        x, rec, xs = self._newton(Y, inputs, as_state(guess, self.model.m, "guess").copy())
        return (x, rec, xs) if return_states else (x, rec)

    def _newton(self, Y, inputs, x):
        """:meth:`solve` on checked arguments: ``Y`` a float array, ``inputs`` a list of
        floats, ``x`` a float array (m,) the start (it is not modified).

        Returns ``(x0, record, states)``.
        """
        m = self.model.m
        iterations = self.iterations
        Hv, xs, J = self._evaluate(x, inputs, iterations > 0)
        r = Y - Hv
        residuals = [math.sqrt(r.dot(r))]          # ‖r‖_2, as numpy.linalg.norm computes it
        status, cond, rank, done = "ok", float("nan"), m, 0
        if iterations:
            with np.errstate(over="ignore", invalid="ignore"):    # a diverging step is recorded
                for it in range(iterations):
                    if self.tol > 0 and residuals[-1] < self.tol:
                        status = "converged"
                        break
                    if not all_finite(J):
                        status = "diverged"
                        break
                    step, rank, sv = _lstsq(J, r, self.rcond)
                    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
                    if rank < m:
                        status = "singular"
                    x_new = x + step
                    if not all_finite(x_new):
                        status = "diverged"
                        break
                    Hn, xs_new, J_new = self._evaluate(x_new, inputs, it < iterations - 1)
                    if not (all_finite(Hn) and all_finite(xs_new)):
                        status = "diverged"
                        break
                    x, r, xs, J = x_new, Y - Hn, xs_new, J_new
                    residuals.append(math.sqrt(r.dot(r)))
                    done += 1
        return x, ObserverRecord(residuals[-1], tuple(residuals), cond, rank, status, done), xs

    def update(self, y, u_prev):
        """One sample: store ``y(k)`` and ``u(k−1)``; estimate ``x̂(k)``.

        Parameters
        ----------
        y : float or array_like (p,)
            The newest measured output ``y(k)``.
        u_prev : float or array_like (nu,)
            The input ``u(k−1)`` applied since the previous sample (ignored on the first
            call, which has no earlier output).

        Returns
        -------
        ndarray (m,) or None
            ``x̂(k)``, or None during the first ``N − 1`` calls (start-up).
        """
        try:
            yv = np.asarray(y, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"y must be {self.p} finite number(s), got {y!r}") from None
        if yv.size != self.p or not all_finite(yv):
            raise ValueError(f"y must be {self.p} finite number(s), got {y!r}")
        u_prev = (as_scalar(u_prev, "u_prev") if self._nu == 1
                  else as_input(u_prev, self._nu, "u_prev"))
        if self._ys and self.N > 1:
            self._us.append(u_prev)
        self._ys.append(yv)
        if not self.ready:
            return None
        inputs = list(self._us)
        if self.warm_start and self.trajectory is not None:
            prev = self.trajectory
            guess = prev[1] if len(prev) > 1 else self.model.step(prev[0], u_prev)
        else:
            guess = self.initial_guess
        x0, rec, states = self._newton(np.concatenate(self._ys), inputs,
                                       np.array(guess, dtype=float))
        self.history.append(rec)
        self.trajectory = states
        return states[-1].copy()

    def __repr__(self):
        return (f"NewtonObserver(model={self.model.name!r}, N={self.N}, "
                f"iterations={self.iterations}, warm_start={self.warm_start})")


def run_observer(observer, outputs, inputs):
    """Feed a recorded run to an observer; return its estimates.

    Parameters
    ----------
    observer : NewtonObserver
        It is :meth:`~NewtonObserver.reset` first.
    outputs : array_like (steps,) or (steps, p)
        ``y(0) … y(steps−1)``.
    inputs : array_like (steps,)
        ``u(0) … u(steps−1)``; ``u(k−1)`` is passed with ``y(k)`` (and 0 with ``y(0)``).

    Returns
    -------
    ndarray (steps, m)
        ``x̂(k)``, NaN during start-up.
    """
    ys = np.asarray(outputs, dtype=float)
    us = np.asarray(inputs, dtype=float).reshape(-1)
    if len(ys) != len(us):
        raise ValueError("outputs and inputs must have the same length, "
                         f"got {len(ys)} and {len(us)}")
    observer.reset()
    est = np.full((len(us), observer.model.m), np.nan)
    for k in range(len(us)):
        xh = observer.update(ys[k], us[k - 1] if k > 0 else 0.0)
        if xh is not None:
            est[k] = xh
    return est


def observability_jacobian(model, x, inputs, N=None):
    """``∂H/∂x`` of eq. (12) at ``x = x(k−N+1)`` for the given window inputs.

    A convenience for the notebooks (its condition number tells how hard the observer's
    Newton step is). ``inputs`` has ``N − 1`` entries; ``N`` defaults to ``len(inputs)+1``.
    The Jacobian is the chain-rule one of :meth:`NewtonObserver.jacobian_H` with the
    linear output ``y = C x``.

    Parameters
    ----------
    model : Model
        The model whose step defines ``H``.
    x : array_like (m,)
        The state ``x(k−N+1)`` at the start of the window.
    inputs : array_like (N − 1,)
        ``U_{N−1} = u(k−N+1) … u(k−1)``.
    N : int, optional
        The window length; must equal ``len(inputs) + 1`` when given.

    Returns
    -------
    ndarray (N, m)
        ``∂H/∂x`` of eq. (12), the matrix inverted in eq. (13).

    Raises
    ------
    ValueError
        When ``N`` does not match ``inputs``, or ``x`` has the wrong shape.
    """
    inputs = np.asarray(inputs, dtype=float).reshape(-1)
    N = len(inputs) + 1 if N is None else int(N)
    if N != len(inputs) + 1:
        raise ValueError(f"inputs must have N-1={N - 1} entries, got {len(inputs)}")
    obs = NewtonObserver(model, N=N)
    return obs.jacobian_H(as_state(x, model.m, "x"), list(inputs))
