"""The exact NMPC that the paper approximates: the same problem, the exact prediction.

The paper replaces the nonlinear program of NMPC by one QP on a frozen-coefficient
prediction (eq. 5). :class:`FullNMPC` keeps everything else of Section II — cost (7) with
``Q`` and ``R``, the horizons ``Hp`` and ``Hu``, the input-rate parametrisation (3)-(4)
(input held after ``Hu``), the range constraints (8)-(10) and the soft outputs of
:class:`~nmpc_teach.MPCSettings` — but predicts with the model's own nonlinear step,

.. math:: x(k+j+1) = f(x(k+j)) + G(x(k+j))\\,x(k+j) + b(x(k+j))\\,u(k+j),

and solves the resulting nonlinear program with IPOPT through CasADi. The solver is built
once per controller, with the state ``x(k)``, ``u(k−1)``, the reference Υ and Section
IV's offsets ``Δf``, ``Δg`` as parameters. IPOPT is a *local* solver: it is started
from the previous plan shifted by one move or, at the first step (and after a failed
one), from the plan of the paper's QP, and can be asked for several starts (``starts=k``).
An unconverged solve is never applied: the receding-horizon base holds the input and
records the status (IPOPT's return status mapped to the package's words by
:func:`ipopt_status`, the raw one in ``StepResult.raw_status``).
A model that is not finite at ``x(k)`` is found by the base before IPOPT runs; one that is
not finite along the nominal prediction, or makes IPOPT stop on an invalid number, gives
the same ``model_error`` status as the paper's NMPC.
"""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np

from .._checks import all_finite, as_int, as_real, format_vector
from ..models import Model
from ..qp import objective, range_rows
from ..settings import MPCSettings
from .base import (MODEL_ERROR, CorrectionParameters, RecedingHorizonController, Solution,
                   nominal_model_error)
from .nmpc import NMPC

__all__ = ["FullNMPC", "IPOPT_SUCCESS", "IPOPT_INVALID_NUMBER", "IPOPT_STATUS", "ipopt_status",
           "failure_status", "symbolic_step"]

IPOPT_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
"""IPOPT's return statuses that count as solved (``"optimal"`` in the StepResult: a local
optimum; ``raw_status`` tells the two apart)."""
IPOPT_INVALID_NUMBER = ("Invalid_Number_Detected",)
"""IPOPT's return status when the model returned NaN or inf at a trial point: a
``model_error`` status (see :class:`~nmpc_teach.controllers.base.RecedingHorizonController`)."""
IPOPT_STATUS = {
    "Solve_Succeeded": "optimal",
    "Solved_To_Acceptable_Level": "optimal",
    "Infeasible_Problem_Detected": "locally_infeasible",
    "Maximum_Iterations_Exceeded": "not_converged",
    "Maximum_CpuTime_Exceeded": "not_converged",
    "Maximum_WallTime_Exceeded": "not_converged",
    "Search_Direction_Becomes_Too_Small": "not_converged",
    "Restoration_Failed": "not_converged",
    "Error_In_Step_Computation": "not_converged",
    "Feasible_Point_Found": "not_converged",
    "Diverging_Iterates": "unbounded",
    "User_Requested_Stop": "not_converged",
}
"""IPOPT's return statuses in the package's words (:attr:`nmpc_teach.StepResult.status`);
any other (``Invalid_Option``, ``Internal_Error``, ...) is ``"solver_error: <IPOPT's status>"``,
and ``Invalid_Number_Detected`` a ``model_error`` (:func:`failure_status`)."""

_IPOPT_MESSAGE = {
    "locally_infeasible": ("IPOPT ({raw}) stopped at a point of locally least constraint "
                           "violation: a local verdict, a feasible plan may exist elsewhere: "
                           "try starts=k (more starts) or soft_output=True"),
    "not_converged": "IPOPT stopped before converging ({raw}); its point is not applied",
    "unbounded": "IPOPT's iterates diverged ({raw})",
}


def ipopt_status(raw):
    """IPOPT's return status in the package's status words.

    Parameters
    ----------
    raw : str
        IPOPT's ``return_status`` (``solver.stats()["return_status"]``).

    Returns
    -------
    str
        ``"optimal"``, ``"locally_infeasible"``, ``"not_converged"``, ``"unbounded"`` or
        ``"solver_error: <raw>"`` (:data:`IPOPT_STATUS`).
    """
    return IPOPT_STATUS.get(str(raw), f"solver_error: {raw}")


def failure_status(model, x, u_prev, Hp, status):
    """The status of a failed IPOPT solve, as the paper's NMPC would name it.

    A model that is not finite along the nominal prediction from ``x(k)`` gives the
    ``model_error`` status of :func:`~nmpc_teach.controllers.base.nominal_model_error`;
    IPOPT's ``Invalid_Number_Detected`` (the model returned NaN or inf at a trial point)
    gives a ``model_error`` naming the state; any other failure keeps IPOPT's status.

    Parameters
    ----------
    model : Model
        The prediction model.
    x : ndarray (m,)
        The state ``x(k)`` (checked).
    u_prev : float or ndarray (nu,)
        ``u(k−1)``.
    Hp : int
        The prediction horizon.
    status : str
        IPOPT's return status.

    Returns
    -------
    str
    """
    error = nominal_model_error(model, x, u_prev, Hp)
    if error is None and status in IPOPT_INVALID_NUMBER:
        error = (f"{MODEL_ERROR}: {model.name} returned a non-finite value along IPOPT's trial "
                 f"moves from x={format_vector(x)} ({status})")
    return error or ipopt_status(status)


def symbolic_step(model, x, u, df, dg):
    """One model step on CasADi symbols, with Section IV's offsets ``Δf``, ``Δg``.

    Parameters
    ----------
    model : Model
        The model (see :meth:`~nmpc_teach.Model.symbolic_coefficients`).
    x : casadi.SX (m, 1)
        The state.
    u : casadi.SX (1, 1) or (nu, 1)
        The input (``nu`` entries for a model with several inputs).
    df, dg : casadi.SX (m, 1) or array_like (m,)
        Assumption 1's offsets: ``Δf_i`` on the free term, ``Δg_i`` on the channel
        coefficient of row ``i`` (zeros for the nominal model).

    Returns
    -------
    casadi.SX (m, 1)
        ``x(k+1)``.

    Raises
    ------
    ValueError
        If the model's functions do not accept symbols.
    """
    m = model.m
    xs = np.array([x[i] for i in range(m)], dtype=object)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)   # casadi's note on numpy calls
            f, G, b = model.symbolic_coefficients(xs)
    except Exception as exc:
        raise ValueError(f"the model's f, G, b must accept CasADi symbols (written with numpy's "
                         f"elementwise functions), but {model!r} raised {type(exc).__name__}: {exc}"
                         ) from None
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)   # numpy scalars times CasADi symbols
        if model.nu > 1:                                  # b (m, nu); Δg is zero (bias form only)
            for i in range(m):
                rows.append(f[i] + df[i] + sum(G[i, j] * xs[j] for j in range(m))
                            + sum(b[i, c] * u[c] for c in range(model.nu)))
            return ca.vertcat(*rows)
        for i in range(m):
            # Assumption 1: Δf_i on the free term, Δg_i on the channel coefficient of row i
            # (the superdiagonal of G, or b for the last row).
            channel = xs[i + 1] if i < m - 1 else u
            rows.append(f[i] + df[i] + sum(G[i, j] * xs[j] for j in range(m)) + b[i] * u
                        + dg[i] * channel)
    return ca.vertcat(*rows)


def _check_symbolic_step(model, seed=0, samples=3):
    """The symbolic step must reproduce ``model.step`` (a ``float()`` on a CasADi symbol,
    for instance, silently gives NaN): compare at the model's check state (``x_check``, where
    its constructor found it finite) and a few random states and inputs. A state at which
    the numeric step itself is not finite (a model defined only on part of the space) says
    nothing about the symbols and is skipped."""
    m, nu = model.m, model.nu
    x, u = ca.SX.sym("x", m), ca.SX.sym("u", nu)
    zero = np.zeros(m)
    step = ca.Function("step", [x, u], [symbolic_step(model, x, u, zero, zero)])
    rng = np.random.default_rng(seed)
    points = [(np.asarray(getattr(model, "x_check", zero), dtype=float),
               0.5 if nu == 1 else np.full(nu, 0.5))]
    points += [(rng.uniform(-1.0, 1.0, m),
                float(rng.uniform(-1.0, 1.0)) if nu == 1 else rng.uniform(-1, 1, nu))
               for _ in range(samples)]
    compared = 0
    for xv, uv in points:
        with np.errstate(all="ignore"):
            want = model.step(xv, uv)
        if not all_finite(want):
            continue
        compared += 1
        got = np.asarray(step(xv, uv), dtype=float).reshape(-1)
        if not (all_finite(got) and np.allclose(got, want, rtol=1e-9, atol=1e-12)):
            raise ValueError(f"the model's f, G, b evaluated on CasADi symbols do not reproduce "
                             f"{model!r}.step at x={xv!r}, u={uv!r} ({got!r} instead of {want!r}): "
                             f"write them with numpy's elementwise functions, without float()")
    if not compared:
        raise ValueError(f"{model!r}.step is not finite at any of the states FullNMPC checks its "
                         f"symbolic step at (x_check and random states in [-1, 1]^{m}): "
                         f"{[p[0].tolist() for p in points]}")


def _range_constraints(rr, U, Y, eps):
    """The general rows of the NLP: the input range (8) on ``U = u(k) … u(k+Hu−1)`` (each
    entry with a finite side), then the output range (9) on ``Y``, one row per finite side
    (``Y + ε ≥ y_min``, ``Y − ε ≤ y_max`` when soft). Returns ``g, lbg, ubg`` as lists."""
    g, lbg, ubg = [], [], []
    if rr.has_input_rows:                                        # (8)
        for i in np.flatnonzero(np.isfinite(rr.u_lo) | np.isfinite(rr.u_hi)):
            g.append(U[int(i)])
            lbg.append(rr.u_lo[i])
            ubg.append(rr.u_hi[i])
    for i in range(rr.y_lo.size):                                # (9), soft or hard
        slack = eps[i] if rr.soft else 0
        if np.isfinite(rr.y_lo[i]):
            g.append(Y[i] + slack)
            lbg.append(rr.y_lo[i])
            ubg.append(np.inf)
        if np.isfinite(rr.y_hi[i]):
            g.append(Y[i] - slack)
            lbg.append(-np.inf)
            ubg.append(rr.y_hi[i])
    return g, lbg, ubg


class FullNMPC(CorrectionParameters, RecedingHorizonController):
    """Section II's problem with the exact nonlinear prediction, solved locally by IPOPT.

    The same cost (7) and ranges (8)-(10) as :class:`~nmpc_teach.NMPC`, with the outputs of
    the model's own step instead of the frozen-coefficient prediction (5): the problem the
    paper approximates. It is a nonconvex program, and IPOPT is a *local* method: it
    returns a KKT point near where it starts. Here that means

    - ``"optimal"`` is a local minimum (an exact minimum along the model, not necessarily
      the best plan): another start can find a lower cost;
    - ``"locally_infeasible"`` (IPOPT's ``Infeasible_Problem_Detected``) means IPOPT
      converged to a point of locally least constraint violation, *not* that no plan
      meets the bounds: a feasible plan may exist elsewhere.

    So where it starts matters. By default (``warm_start=True``) each solve starts from
    the previous plan shifted by one move (a zero move appended), and at the
    first step, after :meth:`reset` or after a failed step, from the plan of the paper's
    QP at the same state (with soft outputs when the hard QP admits none; zeros when
    neither solves). ``warm_start=False`` starts from ``ΔU = 0`` (the cold start).
    ``starts=k`` adds ``k − 1`` seeded random starts (input sequences drawn inside the
    input ranges, reproducible: the generator is re-seeded by :meth:`reset`) and keeps
    the solved plan of lowest cost.

    Parameters
    ----------
    model : Model
        The prediction model; its ``f``, ``G``, ``b`` must accept CasADi symbols
        (:meth:`~nmpc_teach.Model.symbolic_coefficients`), as every model of the package does.
    settings : MPCSettings
        The same settings as :class:`~nmpc_teach.NMPC` (``method`` is not used: the
        prediction is exact; the start's QP uses it).
    tol : float
        IPOPT's convergence tolerance (``ipopt.tol``).
    max_iter : int
        IPOPT's iteration limit.
    warm_start : bool
        Start from the previous plan shifted, or the paper's QP plan (default); else from zero.
    ipopt_options : dict, optional
        More IPOPT options, e.g. ``{"ipopt.print_level": 5}``.
    starts : int
        IPOPT solves per step: the start above and ``starts − 1`` random ones (default 1).
    seed : int
        The seed of the random starts.

    Attributes
    ----------
    solver : casadi.Function
        The NLP solver, built once.
    statuses : list of str
        IPOPT's return status of every solve (every start).
    iterations : list of int
        IPOPT's iteration count of every solve.

    Notes
    -----
    The :class:`~nmpc_teach.StepResult`'s ``status`` is IPOPT's return status in the
    package's words (:func:`ipopt_status`: ``"optimal"``, ``"locally_infeasible"``,
    ``"not_converged"``, ...), ``raw_status`` IPOPT's own, ``iterations`` IPOPT's
    iterations of the chosen solve, ``message`` what a failure means; ``cost`` and
    ``cost_on_model`` agree (the prediction is exact).

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> from nmpc_teach.controllers.full_nmpc import FullNMPC
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> mpc = FullNMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1, u_min=-1, u_max=1))
    >>> res = mpc.step(np.zeros(2), 0.0, np.ones(10))
    >>> res.status, res.raw_status, -1 <= res.u <= 1
    ('optimal', 'Solve_Succeeded', True)
    """

    label = "exact NMPC (IPOPT)"

    def __init__(self, model: Model, settings: MPCSettings, tol=1e-10, max_iter=200,
                 warm_start=True, ipopt_options=None, starts=1, seed=0):
        super().__init__(model, settings)
        _check_symbolic_step(model)
        self.tol = as_real(tol, "tol", positive=True)
        if (isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer))
                or max_iter < 1):
            raise ValueError(f"max_iter must be an integer ≥ 1, got {max_iter!r}")
        if not isinstance(warm_start, bool):
            raise ValueError(f"warm_start must be True or False, got {warm_start!r}")
        if ipopt_options is not None and not isinstance(ipopt_options, dict):
            raise ValueError(f"ipopt_options must be None or a dict, got {ipopt_options!r}")
        self.starts = as_int(starts, "starts", minimum=1)
        self.seed = as_int(seed, "seed", minimum=0)
        self.max_iter = int(max_iter)
        self.warm_start = warm_start
        self.statuses, self.iterations = [], []
        self._build(dict(ipopt_options or {}))
        self._qp = None                 # the paper's QP for the first start, built when needed
        self.reset()

    def reset(self):
        """Forget the stored plan and the warm start; re-seed the random starts."""
        super().reset()
        self._guess = None
        self._rng = np.random.default_rng(self.seed)

    # -- the NLP, built once ---------------------------------------------------------------
    def _build(self, extra):
        self._solver(extra, *self._problem())

    def _solver(self, extra, dU, eps, x0, u_prev, ref, df, dg, Y, cost, g, lbg, ubg, rr):
        """The NLP and its bounds from the problem's symbols (``Hu`` here: the length of ΔU)."""
        Hu = dU.shape[0]
        z = ca.vertcat(dU, eps)
        p = ca.vertcat(x0, u_prev, ref, df, dg)
        self._nz = z.shape[0]
        self._lbx = np.r_[rr.du_lo, np.zeros(self._nz - Hu)]        # (10) and ε ≥ 0 as bounds
        self._ubx = np.r_[rr.du_hi, np.full(self._nz - Hu, np.inf)]
        self._lbg, self._ubg = np.array(lbg, float), np.array(ubg, float)
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.tol": self.tol, "ipopt.max_iter": self.max_iter,
                "ipopt.bound_relax_factor": 0.0}     # bounds exactly, not relaxed by 1e-8
        opts.update(extra)
        nlp = {"x": z, "p": p, "f": cost, "g": ca.vertcat(*g) if g else ca.SX.zeros(0)}
        self.solver = ca.nlpsol("full_nmpc", "ipopt", nlp, opts)
        self._outputs = ca.Function("Y", [dU, p], [Y])
        self._cost = ca.Function("V", [z, p], [cost])

    def _problem(self):
        """The symbols of the NLP for ``nu`` inputs and ``ny`` outputs, stacked time-major
        (ΔU of ``nu·Hu``, Y and Υ of ``ny·Hp``): the prediction by the model's own step, the
        cost :func:`~nmpc_teach.qp.objective` and the rows of :func:`~nmpc_teach.qp.range_rows`."""
        s, m, nu, ny = self.settings, self.model.m, self.settings.nu, self.settings.ny
        Hp, Hu = s.Hp, s.Hu
        rr = range_rows(s)                                           # the ranges (8)-(10)
        dU = ca.SX.sym("dU", nu * Hu)
        eps = ca.SX.sym("eps", ny * Hp) if rr.soft else ca.SX.zeros(0)
        x0, u_prev = ca.SX.sym("x", m), ca.SX.sym("u_prev", nu)
        ref = ca.SX.sym("ref", ny * Hp)
        df, dg = ca.SX.sym("df", m), ca.SX.sym("dg", m)
        moves = [dU[i * nu:(i + 1) * nu] for i in range(Hu)]
        U = [u_prev + sum(moves[:min(j, Hu - 1) + 1]) for j in range(Hp)]          # eq. (3)-(4)
        C = self.model.C.reshape(ny, m)
        x, ys = x0, []
        for j in range(Hp):
            x = symbolic_step(self.model, x, U[j], df, dg)
            ys += [sum(C[r, i] * x[i] for i in range(m) if C[r, i]) for r in range(ny)]
        Y = ca.vertcat(*ys)
        cost = objective(s, Y, ref, dU, eps if rr.soft else None)   # V(k), eq. (7)
        g, lbg, ubg = _range_constraints(rr, ca.vertcat(*U[:Hu]), Y, eps)
        return dU, eps, x0, u_prev, ref, df, dg, Y, cost, g, lbg, ubg, rr

    # -- one step -----------------------------------------------------------------------
    def _parameters(self, x, u_prev, reference, model):
        return np.r_[x, u_prev, reference, *self.offsets(model)]

    def _qp_start(self, x, u_prev, reference, model):
        """The first start: the plan of the paper's QP at this state (its soft-output QP
        when the hard one admits no plan), slacks included; zeros when neither solves."""
        s = self.settings
        if self._qp is None:
            self._qp = [NMPC(self.model, s)]
            if s.has_output_bounds and not s.soft_output:
                self._qp.append(NMPC(self.model, s.replace(soft_output=True)))
        for qp in self._qp:
            with np.errstate(all="ignore"):
                sol = qp.optimize(x, u_prev, reference, model)
            if sol.dU is not None:
                eps = np.zeros(self._nz - sol.dU.size)
                if eps.size and sol.prediction is not None:      # the slacks the plan needs
                    rr = range_rows(s)
                    y = sol.y_pred
                    eps = np.maximum(np.maximum(rr.y_lo - y, y - rr.y_hi), 0.0)
                return np.r_[sol.dU, eps]
        return np.zeros(self._nz)

    def _random_start(self, u_prev):
        """A seeded random start: inputs drawn inside the input range (``u(k−1) ± 1`` where a
        side is unbounded), as moves clipped to the move range; slacks zero."""
        s, nu, Hu = self.settings, self.settings.nu, self.settings.Hu
        rr = range_rows(s)
        held = np.tile(np.reshape(u_prev, -1), Hu)
        lo = np.where(np.isfinite(rr.u_lo), rr.u_lo, held - 1.0)
        hi = np.where(np.isfinite(rr.u_hi), rr.u_hi, held + 1.0)
        U = self._rng.uniform(lo, hi).reshape(Hu, nu)
        dU = np.diff(np.vstack([np.reshape(u_prev, (1, nu)), U]), axis=0).reshape(-1)
        dU = np.clip(dU, rr.du_lo, rr.du_hi)
        return np.r_[dU, np.zeros(self._nz - dU.size)]

    def optimize(self, x, u_prev, reference, model):
        """IPOPT solves of the exact NLP from the start (and ``starts − 1`` random ones).

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            The checked ``Υ``.
        model : Model
            ``self.model`` or its corrected version (see :meth:`step_model`).

        Returns
        -------
        nmpc_teach.controllers.base.Solution
            The solved plan of lowest cost: ``status`` ``"optimal"`` when IPOPT returns one
            of :data:`IPOPT_SUCCESS` with a finite plan; else the status of the first
            start (:func:`failure_status`), ``raw_status`` IPOPT's own.
        """
        s, nu = self.settings, self.settings.nu
        Hu = nu * s.Hu                                               # the length of ΔU
        p = self._parameters(x, u_prev, reference, model)
        if not self.warm_start:
            first = np.zeros(self._nz)
        elif self._guess is not None:
            first = self._guess
        else:
            first = self._qp_start(x, u_prev, reference, model)
        best, failure = None, None
        for i in range(self.starts):
            guess = first if i == 0 else self._random_start(u_prev)
            sol = self.solver(x0=guess, p=p, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg,
                              ubg=self._ubg)
            stats = self.solver.stats()
            raw = str(stats.get("return_status", "unknown"))
            self.statuses.append(raw)
            self.iterations.append(int(stats.get("iter_count", -1)))
            z = np.asarray(sol["x"], dtype=float).reshape(-1)
            cost = float(sol["f"])
            if raw in IPOPT_SUCCESS and all_finite(z) and np.isfinite(cost):
                if best is None or cost < best[1]:
                    best = (z, cost, raw, self.iterations[-1])
            elif failure is None:
                failure = (raw, self.iterations[-1])
        if best is None:
            self._guess = None                          # the next step starts from the QP's plan
            zero = np.zeros(Hu)
            raw, its = failure
            status = failure_status(model, x, u_prev, s.Hp, raw)
            message = _IPOPT_MESSAGE.get(status, "").format(raw=raw)
            if self.starts > 1 and message:
                message += f" (all {self.starts} starts failed)"
            return Solution(None, status, np.asarray(self._outputs(zero, p), float).reshape(-1),
                            raw_status=raw, message=message, iterations=its)
        z, cost, raw, its = best
        dU = z[:Hu].copy()
        self._guess = np.r_[dU[nu:], np.zeros(nu), z[Hu:]]
        y_pred = np.asarray(self._outputs(dU, p), float).reshape(-1)
        slack = max(float(np.max(z[Hu:], initial=0.0)), 0.0)
        return Solution(dU, "optimal", y_pred, cost, slack, model_cost=cost, raw_status=raw,
                        iterations=its)
