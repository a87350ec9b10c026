"""do-mpc's ``MPC`` on one of our models, behind the receding-horizon contract.

do-mpc is the package a user would install for NMPC; :class:`DoMPC` sets it up as its
documentation does (a discrete model, ``set_objective`` on the output error, ``set_rterm``
on the input change, bounds, the reference as a time-varying parameter), so that notebook
08 can run it beside the paper's QP and the exact NMPC on the same plant.

What do-mpc's formulation cannot express of the paper's problem (each measured in
notebook 08): no control horizon — every input of the horizon is free, with the move
penalty on every stage (the paper: ``Hu`` moves, the input held after them); no bound on
``Δu``; output constraints (``set_nl_cons``) act on the states ``x(k) … x(k+Hp−1)``, the
current one included, instead of on ``y(k+1) … y(k+Hp)``.

A failed solve is never applied; its status is the exact NMPC's
(:func:`~nmpc_teach.controllers.full_nmpc.failure_status`): ``model_error`` where the model
is not finite along the nominal prediction or IPOPT met an invalid number, else IPOPT's
status in the package's words (:func:`~nmpc_teach.controllers.full_nmpc.ipopt_status`).
"""

from __future__ import annotations

import warnings

import numpy as np
from casadi import vertcat as ca_vertcat

from .._checks import as_real
from .._optional import import_do_mpc
from ..models import Model
from ..predictor import simulate_inputs
from ..qp import objective
from ..settings import MPCSettings
from .base import CorrectionParameters, RecedingHorizonController, Solution
from .full_nmpc import failure_status, symbolic_step

__all__ = ["DoMPC"]


def _step_weight(W, n, H, name):
    """The one ``n × n`` weight of every step of a stacked weight ``I_H ⊗ W_1`` (do-mpc's
    ``lterm`` is one expression for every stage; ``c·I`` with one channel)."""
    W1 = W[:n, :n]
    if not np.allclose(W, np.kron(np.eye(H), W1)):
        one = (f"{name} = c·I" if n == 1
               else f"{name} as one ({n}, {n}) weight on every stage (I ⊗ W)")
        raise ValueError(f"do-mpc's objective here takes {one} (one weight on every stage), "
                         f"got {W!r}")
    return W1


class DoMPC(CorrectionParameters, RecedingHorizonController):
    """do-mpc's ``MPC`` on one of our models, behind the receding-horizon contract.

    The do-mpc problem has ``n_horizon = Hp`` free inputs with the move penalty
    ``R (u_j − u_{j−1})²`` on every stage (``set_rterm``), the cost
    ``Q (y_j − r_j)²`` on the outputs (``lterm`` on stages 1 … Hp−1 and ``mterm`` on
    stage Hp; stage 0's term is a constant), the input bounds as ``bounds``, and the
    output bounds as ``set_nl_cons`` (on stages 0 … Hp−1, do-mpc's convention). The
    reference and Section IV's offsets ``Δf``, ``Δg`` are time-varying parameters, so the
    corrected model works too.

    Parameters
    ----------
    model : Model
        The prediction model (its step is written on do-mpc's CasADi symbols with
        :func:`nmpc_teach.controllers.full_nmpc.symbolic_step`).
    settings : MPCSettings
        ``Hp``, ``Q = c·I``, ``R = c·I``, ``u_min``, ``u_max``, ``y_min``, ``y_max``;
        ``Hu`` is not used (do-mpc has no control horizon: the controller's ``Hu`` is
        ``Hp``). With several inputs and outputs: ``Q`` one ``(ny, ny)`` weight on every
        stage, ``R`` one diagonal ``(nu,)`` on every stage (do-mpc's ``set_rterm`` is one
        factor per input), bounds per channel.
    tol : float
        IPOPT's tolerance.

    Raises
    ------
    ValueError
        For what do-mpc cannot express here: bounds on ``Δu``, soft outputs, ``Q`` or ``R``
        not a multiple of the identity.
    """

    label = "do-mpc MPC"

    def __init__(self, model: Model, settings: MPCSettings, tol=1e-10):
        if not isinstance(settings, MPCSettings):
            raise ValueError(f"settings must be an MPCSettings, got {type(settings).__name__}")
        if settings.du_min is not None or settings.du_max is not None:
            raise ValueError("do-mpc's MPC has no bound on the input change Δu "
                             f"(du_min={settings.du_min}, du_max={settings.du_max} given)")
        if settings.soft_output:
            raise ValueError("DoMPC supports hard output bounds only (soft_output=True given)")
        super().__init__(model, settings.replace(Hu=settings.Hp))
        self.tol = as_real(tol, "tol", positive=True)
        self.statuses = []
        self._offsets = (np.zeros(model.m), np.zeros(model.m))
        self._ref = np.zeros(self.settings.ny * self.settings.Hp)
        with warnings.catch_warnings():    # do-mpc's setup calls numpy on CasADi values
            warnings.simplefilter("ignore", FutureWarning)
            self.mpc = self._build()

    def _build(self):
        """do-mpc's ``MPC`` as its documentation sets it up, for ``nu`` inputs and ``ny`` outputs:
        ``Q`` one ``(ny, ny)`` weight and ``R`` one diagonal on every stage."""
        s, mdl, m, nu, ny = (self.settings, self.model, self.model.m, self.settings.nu,
                             self.settings.ny)
        Q = _step_weight(s.Qm, ny, s.Hp, "Q")
        R = _step_weight(s.Rm, nu, s.Hp, "R")
        if not np.allclose(R, np.diag(np.diag(R))):
            raise ValueError("do-mpc's set_rterm takes one factor per input: R must be diagonal, "
                             f"got {R!r}")
        do_mpc = import_do_mpc()            # imported when a controller is built (1–2 s)
        dm = do_mpc.model.Model("discrete", "SX")
        x = dm.set_variable("_x", "x", shape=(m, 1))
        u = dm.set_variable("_u", "u", shape=(nu, 1))
        dm.set_variable("_tvp", "r", shape=(ny, 1))
        df = dm.set_variable("_tvp", "df", shape=(m, 1))
        dg = dm.set_variable("_tvp", "dg", shape=(m, 1))
        dm.set_rhs("x", symbolic_step(mdl, x, u, df, dg))
        C = mdl.C.reshape(ny, m)
        rows = [sum((float(C[r, i]) * x[i] for i in range(m) if C[r, i]), 0 * x[0])
                for r in range(ny)]
        dm.set_expression("y", ca_vertcat(*rows))
        dm.setup()
        mpc = do_mpc.controller.MPC(dm)
        mpc.settings.n_horizon = s.Hp
        mpc.settings.t_step = 1.0
        mpc.settings.store_full_solution = False
        mpc.settings.nlpsol_opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                                    "ipopt.tol": self.tol}
        y, ref = dm.aux["y"], dm.tvp["r"]            # the model's symbols after setup()
        e = y - ref
        cost = sum(float(Q[i, j]) * e[i] * e[j] for i in range(ny) for j in range(ny) if Q[i, j])
        mpc.set_objective(lterm=cost, mterm=cost)
        mpc.set_rterm(u=np.diag(R).copy())
        for side, name in (("lower", "u_min"), ("upper", "u_max")):
            if getattr(s, name) is not None:
                mpc.bounds[side, "_u", "u"] = s.channel_bounds(name)
        if s.y_max is not None:
            mpc.set_nl_cons("y_max", y, ub=s.channel_bounds("y_max"))
        if s.y_min is not None:
            mpc.set_nl_cons("y_min", -y, ub=-s.channel_bounds("y_min"))
        mpc.set_tvp_fun(self._tvp_function(mpc.get_tvp_template()))
        mpc.setup()
        mpc.x0 = np.zeros(m)
        mpc.set_initial_guess()
        return mpc

    def _tvp_function(self, tvp):
        """do-mpc's time-varying parameters at each solve: the reference (stage ``i``:
        ``r(k+i)``; stage 0's term is a constant) and Section IV's offsets on every stage."""
        Hp, ny = self.settings.Hp, self.settings.ny

        def tvp_fun(t_now):
            r = self._ref.reshape(Hp, ny)
            tvp["_tvp", 0, "r"] = r[0]                  # stage 0: a constant term
            for i in range(1, Hp + 1):
                tvp["_tvp", i, "r"] = r[i - 1]          # stage i: r(k+i)
            for i in range(Hp + 1):
                tvp["_tvp", i, "df"] = self._offsets[0]
                tvp["_tvp", i, "dg"] = self._offsets[1]
            return tvp
        return tvp_fun

    def optimize(self, x, u_prev, reference, model):
        """One ``make_step`` of do-mpc from ``x`` with ``u(k−1)`` as its previous input.

        Parameters
        ----------
        x : ndarray (m,)
            The checked state ``x(k)``.
        u_prev : float
            ``u(k−1)``.
        reference : ndarray (Hp,)
            The checked ``r(k+1) … r(k+Hp)``.
        model : Model
            ``self.model`` or its corrected version.

        Returns
        -------
        nmpc_teach.controllers.base.Solution
            The moves ``Δu`` of do-mpc's whole input trajectory (``Hp`` of them).
        """
        s, mpc, nu = self.settings, self.mpc, self.settings.nu
        self._offsets = self.offsets(model)
        self._ref = reference
        up = np.reshape(u_prev, (nu, 1))
        mpc.u0 = up
        mpc.make_step(x.reshape(-1, 1))
        stats = mpc.solver_stats
        status = str(stats.get("return_status", "unknown"))
        self.statuses.append(status)
        U = np.array([np.asarray(mpc.opt_x_num["_u", j, 0], dtype=float).reshape(-1)
                      for j in range(s.Hp)])
        dU = np.diff(np.vstack([up.T, U]), axis=0).reshape(-1)       # time-major
        if not stats.get("success", False) or not np.all(np.isfinite(dU)):
            mpc.x0, mpc.u0 = x, up
            mpc.set_initial_guess()                     # do not warm-start from a failed solve
            y0 = (simulate_inputs(model, x, u_prev, np.zeros(nu * s.Hu), s.Hp)
                  @ model.C.T).reshape(-1)
            return Solution(None, failure_status(model, x, u_prev, s.Hp, status), y0,
                            raw_status=status)
        y_pred = np.concatenate([np.atleast_1d(model.C @ np.asarray(mpc.opt_x_num["_x", j, 0, -1],
                                                                    dtype=float).reshape(-1))
                                 for j in range(1, s.Hp + 1)])
        return Solution(dU, "optimal", y_pred, objective(s, y_pred, reference, dU),
                        raw_status=status)
