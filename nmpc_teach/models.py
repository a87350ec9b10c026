"""Discrete-time models in state-dependent-coefficient form.

Every model of the collection is written as

.. math::  x(k+1) = f(x(k)) + G(x(k))\\,x(k) + b(x(k))\\,u(k), \\qquad y(k) = C x(k),

(see the design notes). With ``nu`` inputs and ``ny`` outputs, ``u`` has shape ``(nu,)``,
``b(x)`` shape ``(m, nu)``, ``C`` shape ``(ny, m)`` and ``y`` shape ``(ny,)``; the SISO
case ``nu = ny = 1`` keeps ``b(x)`` of shape ``(m,)``, ``C`` of shape ``(m,)`` and scalar
``u`` and ``y``. The paper's classes of Section II map onto it as

* linear systems: ``f = 0``, ``G = A``, ``b = B``;
* strict-feedback systems (form (2), Sections III and IV):
  ``x_i(k+1) = f_i(x) + g_i(x) x_{i+1}``, ``x_m(k+1) = f_m(x) + g_m(x) u``, so
  ``G`` carries ``g_1 ... g_{m-1}`` on its superdiagonal (plus any constant
  linear coupling) and ``b = g_m e_m``.

The coefficient ``g_i`` of row ``i`` multiplies the row's *channel*: ``x_{i+1}``
for ``i < m`` and ``u`` for ``i = m``. Section IV corrects ``f_i`` and ``g_i``;
:meth:`Model.corrected` applies such a correction.
"""

from __future__ import annotations

import numpy as np

from ._checks import (as_int, as_output_matrix, as_output_row, as_state, check_model_functions,
                      differences_jacobian, input_matrix_problem, input_shape, shape_ok)
from .channels import input_count_from, output_source

__all__ = ["Model", "LinearModel", "StrictFeedbackModel", "CorrectedModel"]


class Model:
    """A model ``x(k+1) = f(x) + G(x) x + b(x) u``, ``y = C x`` (SISO or several inputs, outputs).

    Parameters
    ----------
    f : callable
        ``f(x) -> array (m,)``, the part of the step not multiplied by a state or the input.
    G : callable or array_like
        ``G(x) -> array (m, m)``, the state-dependent coefficient of the state
        (a constant matrix is accepted).
    b : callable or array_like
        ``b(x) -> array (m,)``, the state-dependent input coefficient (a constant
        vector is accepted); with ``nu`` inputs ``b(x) -> array (m, nu)``, one column per input.
    C : array_like
        The output row ``C_y`` of length ``m``: ``y = C x`` (one row: a single output), or
        an ``(ny, m)`` matrix for ``ny`` outputs.
    m : int, optional
        The state dimension; inferred from ``C`` when omitted.
    jacobian : callable, optional
        ``jacobian(x, u) -> (A, B)``, the exact Jacobians of :meth:`step` with respect
        to ``x`` (m x m) and ``u`` (m,). When omitted, :meth:`jacobian` uses central
        finite differences (step ``1e-6``, relative to the size of the argument).
    name : str, optional
        A label used in plots and messages.
    x_check : array_like (m,), optional
        The state at which the constructor evaluates the model's functions once (``f``,
        ``G``, ``b`` and ``jacobian(x_check, 0)``) to check what they return; default
        zeros. Give one where the functions are defined when they are not at zero (a
        model that divides by ``x_1``, say). Kept as the attribute ``x_check`` (the exact
        NMPC checks its symbolic step there too).
    nu : int, optional
        The number of inputs; inferred from ``b`` when omitted (the number of columns of
        a constant ``b``, or of ``b(x_check)``; one column, or a vector: 1). Given, it is
        checked: a ``b`` of another width is refused here, with the shape it needs
        (``b(x)`` of shape ``(m,)`` for ``nu=2`` is one column; ``(m, 2)`` is wanted).

    Attributes
    ----------
    m, nu, ny : int
        The numbers of states, inputs and outputs.

    Raises
    ------
    ValueError
        When ``C`` is not one row (or an ``(ny, m)`` matrix) of finite numbers, or a
        function, evaluated at ``x_check``, raises, returns the wrong shape (an ``f`` of 3
        entries for a ``C`` of 2, say) or a non-finite value; the message names the function
        and the shapes.

    Examples
    --------
    A pendulum-like model: ``f`` carries the nonlinearity, ``G`` and ``b`` are constant:

    >>> import numpy as np, nmpc_teach as nt
    >>> m = nt.Model(lambda x: np.array([0.0, 0.1 * np.sin(x[0])]), [[1.0, 0.1], [0.0, 0.9]],
    ...              [0.0, 0.1], [1.0, 0.0], name="pendulum-like")
    >>> m.m, m.nu, m.ny
    (2, 1, 1)
    >>> m.step([0.5, 0.0], 1.0).round(4), m.output([0.5, 0.0])
    (array([0.5   , 0.1479]), 0.5)
    """

    def __init__(self, f, G, b, C, m=None, jacobian=None, name="model", x_check=None, nu=None):
        if m is not None:
            m = as_int(m, "m", minimum=1)
        self.C = as_output_matrix(C, m)
        self.m = self.C.shape[-1]
        self.ny = 1 if self.C.ndim == 1 else self.C.shape[0]
        self._m_from = f"m={m}" if m is not None else \
            f"C has {self.m} entries" if self.C.ndim == 1 else f"C has shape {self.C.shape}"
        b_shape = input_shape(b, self.m, x_check) if self._checks_b else None
        self.nu, nu_src = input_count_from(b, b_shape, self.m, nu)
        self._channel_sources = {"nu": nu_src, "ny": output_source(self.C)}
        self._b_word = "b(x)" if callable(b) else "b"
        self._b_kind = "vector" if self.nu == 1 else (self.m, self.nu)     # for the checks
        self._f = f if callable(f) else _const(self._constant(f, "vector", "f"))
        self._G = G if callable(G) else _const(self._constant(G, "matrix", "G"))
        if b_shape is not None:           # b's width and rows, named with the shape it needs
            problem = input_matrix_problem(b_shape, self.m, self._m_from, self.nu,
                                           (nu_src if nu is not None
                                            else f"nu={self.nu}, its columns"),
                                           "b(x) must return" if callable(b) else "b must have")
            if problem:
                raise ValueError(f"{type(self).__name__}(name={name!r}, m={self.m}): {problem}")
        self._b = b if callable(b) else _const(self._constant(b, self._b_kind, "b"))
        if jacobian is not None and not callable(jacobian):
            raise ValueError(f"jacobian must be None or a callable jacobian(x, u) -> (A, B), "
                             f"got {jacobian!r}")
        self._jacobian = jacobian
        self.name = name
        self.x_check = check_model_functions(repr(self), self.m, self._m_from,
                                             self._functions_to_check(f, G, b), jacobian, x_check,
                                             self.nu)

    _checks_b = True            # the constructor checks a user's b (subclasses build their own)

    # -- the check at construction -------------------------------------------------------
    def _functions_to_check(self, f, G, b):
        """``(name, function, "vector" or "matrix")`` of each function the user gave, for
        :func:`~nmpc_teach._checks.check_model_functions`."""
        return [(nm, fn, kind) for nm, fn, kind in
                (("f", f, "vector"), ("G", G, "matrix"), ("b", b, self._b_kind)) if callable(fn)]

    def _constant(self, value, kind, name):
        """A constant coefficient given as an array: of the right shape and finite."""
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a callable or an array of numbers, "
                             f"got {value!r}") from None
        shape = (self.m,) if kind == "vector" else (self.m, self.m) if kind == "matrix" else kind
        if not (arr.shape == kind if isinstance(kind, tuple) else shape_ok(arr, self.m, kind)):
            raise ValueError(f"{name} must have shape {shape} ({self._m_from}: m={self.m} "
                             f"states), got shape {arr.shape}: {value!r}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite, got {value!r}")
        return arr.reshape(shape)

    # -- coefficients -----------------------------------------------------------------
    def f(self, x):
        """The free term ``f(x)`` (length m): the ``f_i`` of form (2).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        ndarray (m,)
        """
        return np.asarray(self._f(x), dtype=float).reshape(self.m)

    def G(self, x):
        """The state coefficient ``G(x)`` (m x m): ``g_1 … g_{m−1}`` of form (2) on the
        superdiagonal, plus any linear coupling.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        ndarray (m, m)
        """
        return np.asarray(self._G(x), dtype=float).reshape(self.m, self.m)

    def b(self, x):
        """The input coefficient ``b(x)`` (length m; ``(m, nu)`` with several inputs):
        ``g_m e_m`` for form (2).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        ndarray (m,) or (m, nu)
        """
        if self.nu == 1:
            return np.asarray(self._b(x), dtype=float).reshape(self.m)
        return np.asarray(self._b(x), dtype=float).reshape(self.m, self.nu)

    def coefficients(self, x):
        """Return ``(f(x), G(x), b(x))`` at one state.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        f : ndarray (m,)
            The free term.
        G : ndarray (m, m)
            The state coefficient.
        b : ndarray (m,) or (m, nu)
            The input coefficient.
        """
        return self.f(x), self.G(x), self.b(x)

    def shared_coefficients(self, x):
        """:meth:`coefficients` for a caller that only reads them: the predictor's once per
        horizon step. A model may return cached, read-only arrays here
        (:class:`StrictFeedbackModel` reuses ``G`` and ``b`` while ``g(x)`` is unchanged).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        f, G, b : ndarray
            As :meth:`coefficients`; not to be modified.
        """
        return self.coefficients(x)

    # -- simulation ---------------------------------------------------------------------
    def symbolic_coefficients(self, x):
        """``(f(x), G(x), b(x))`` on symbols: the model's own functions, unconverted.

        The exact NMPC (:class:`nmpc_teach.controllers.full_nmpc.FullNMPC`) calls this once with a
        state of CasADi symbols (an object array) to build its nonlinear prediction. It
        works when the model's functions are written with numpy's elementwise functions
        and array construction (``np.sin``, ``np.array([...])``, ``+``, ``*``, ``/``), as
        every model of the package is; a function that converts to float or assigns into
        a float array does not accept symbols.

        Parameters
        ----------
        x : ndarray (m,) of object
            The state as symbols (or numbers).

        Returns
        -------
        f : ndarray (m,) of object
        G : ndarray (m, m) of object
        b : ndarray (m,) or (m, nu) of object
        """
        m = self.m
        return (np.asarray(self._f(x), dtype=object).reshape(m),
                np.asarray(self._G(x), dtype=object).reshape(m, m),
                np.asarray(self._b(x), dtype=object).reshape((m,) if self.nu == 1
                                                             else (m, self.nu)))

    def step(self, x, u):
        """One step of the model: ``x(k+1) = f(x) + G(x) x + b(x) u``.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.
        u : float or array_like (nu,)
            The input ``u(k)``.

        Returns
        -------
        numpy.ndarray, shape (m,)
            The next state ``x(k+1)``.
        """
        x = self._state(x)
        if self.nu == 1:
            return self.f(x) + self.G(x) @ x + self.b(x) * float(u)
        return self.f(x) + self.G(x) @ x + self.b(x) @ self._input(u)

    def output(self, x):
        """The output ``y = C x`` (``y(k) = C_y x(k)`` of Sections II and IV).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state.

        Returns
        -------
        float or ndarray (ny,)
            A float for one output, ``C x`` of shape ``(ny,)`` for several.
        """
        if self.ny == 1:
            return float(self.C @ self._state(x))
        return self.C @ self._state(x)

    def _state(self, x):
        """``x`` as a float array, checked to have shape ``(m,)`` (a cheap check for the
        per-step methods; :func:`as_state` also checks finiteness)."""
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.m,):
            raise ValueError(f"x must have shape ({self.m},), got shape {arr.shape}: {x!r}")
        return arr

    def _input(self, u):              # u as nu floats (several inputs), of shape (nu,)
        arr = np.asarray(u, dtype=float)
        if arr.shape != (self.nu,):
            raise ValueError(f"{self.name}: u must have shape ({self.nu},) (nu={self.nu} inputs), "
                             f"got shape {arr.shape}: {u!r}")
        return arr

    def __call__(self, x, u, k=None):
        """Plant protocol of :func:`nmpc_teach.simulate`: ``plant(x, u, k) -> x_next``.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.
        u : float or array_like (nu,)
            The input ``u(k)``.
        k : int, optional
            The time step; ignored (the model is time-invariant).

        Returns
        -------
        ndarray (m,)
            ``x(k+1)``, as :meth:`step`.
        """
        return self.step(x, u)

    @property
    def has_exact_jacobian(self):
        """True when the model was given its analytic ``jacobian`` (else :meth:`jacobian`
        takes central finite differences)."""
        return self._jacobian is not None

    def jacobian(self, x, u):
        """Jacobians of :meth:`step`: ``(dx+/dx (m x m), dx+/du (m,) or (m, nu))``.

        Uses the analytic ``jacobian`` given to the constructor, else central finite
        differences (step ``1e-6 · max(1, |argument|)``).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.
        u : float or array_like (nu,)
            The input ``u(k)``.

        Returns
        -------
        A : ndarray (m, m)
            ``∂x(k+1)/∂x(k)``.
        B : ndarray (m,) or (m, nu)
            ``∂x(k+1)/∂u(k)``.
        """
        x = self._state(x)
        u = float(u) if self.nu == 1 else self._input(u)
        if self._jacobian is not None:
            A, B = self._jacobian(x, u)
            return (np.asarray(A, float).reshape(self.m, self.m),
                    np.asarray(B, float).reshape(self.m if self.nu == 1 else (self.m, self.nu)))
        if self.nu > 1:
            return differences_jacobian(self.step, x, u)
        A = np.empty((self.m, self.m))
        for j in range(self.m):
            h = 1e-6 * max(1.0, abs(x[j]))
            e = np.zeros(self.m)
            e[j] = h
            A[:, j] = (self.step(x + e, u) - self.step(x - e, u)) / (2 * h)
        h = 1e-6 * max(1.0, abs(float(u)))
        B = (self.step(x, u + h) - self.step(x, u - h)) / (2 * h)
        return A, B

    def _siso_only(self, what):       # Section IV's chain: one input, one output
        if self.nu > 1 or self.ny > 1:
            raise ValueError(f"{what} is defined for the paper's single-input single-output chain "
                             f"(form (2)); {self!r} has nu={self.nu} inputs "
                             f"and ny={self.ny} outputs")

    # -- Section IV ---------------------------------------------------------------------
    def channel(self, x, u):
        """The channel of each row, ``[x_2, ..., x_m, u]`` (Section IV, matrix ``B_i``).

        Row ``i`` of form (2) multiplies its coefficient ``g_i`` by ``x_{i+1}`` (by ``u``
        for ``i = m``); these are the second column of Section IV's ``B_i``.

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.
        u : float
            The input ``u(k)``.

        Returns
        -------
        ndarray (m,)
            ``[x_2(k), ..., x_m(k), u(k)]``.
        """
        self._siso_only("channel (Section IV's B_i)")
        x = self._state(x)
        c = np.empty(self.m)
        c[:-1] = x[1:]
        c[-1] = float(u)
        return c

    def corrected(self, delta_f, delta_g, delta_y=0.0):
        """Return the model with Section IV's corrections applied.

        ``f_i -> f_i + delta_f[i]`` and the channel coefficient of row ``i``
        (``G[i, i+1]`` for ``i < m``, ``b[m]`` for the last row) ``-> g_i + delta_g[i]``.
        With several inputs there is no single channel per row: only the bias form
        (``delta_g = 0``) is accepted.

        Parameters
        ----------
        delta_f, delta_g : array_like, shape (m,)
            The corrections ``Δf_i`` and ``Δg_i`` (Assumption 1), held constant.
        delta_y : float or array_like (ny,)
            An output offset: the corrected model's output is ``y = C x + delta_y`` (the
            textbook output disturbance of :class:`~nmpc_teach.DisturbanceEstimator`,
            ``kind="output"``). Default 0 (Section IV corrects the state equation only).

        Returns
        -------
        Model
            A new model; this one is unchanged.
        """
        df = as_state(delta_f, self.m, "delta_f")
        dg = as_state(delta_g, self.m, "delta_g")
        dy = (np.asarray(delta_y, dtype=float) if np.ndim(delta_y)
              else np.full(self.ny, float(delta_y)))
        dy = as_state(dy, self.ny, "delta_y")
        if self.nu > 1 and np.any(dg != 0):
            raise ValueError(f"{self!r} has nu={self.nu} inputs: Section IV's channel correction "
                             f"delta_g is defined for one input only; "
                             f"pass delta_g=0 (the bias form), got {dg!r}")
        return CorrectedModel(self, df, dg, dy if np.any(dy != 0) else None)

    def __repr__(self):
        io = "" if self.nu == 1 and self.ny == 1 else f", nu={self.nu}, ny={self.ny}"
        return f"{type(self).__name__}(name={self.name!r}, m={self.m}{io})"


def _const(value):
    def fn(x):
        return value
    return fn


class LinearModel(Model):
    """A linear model ``x(k+1) = A x + B u``, ``y = C x`` (the paper's first class).

    Parameters
    ----------
    A : array_like, shape (m, m)
        The state matrix (the ``c_ij`` of Section II's linear systems).
    B : array_like, shape (m,), (m, 1) or (m, nu)
        The input vector (the ``c_iu``), or one column per input.
    C : array_like, shape (m,), (1, m) or (ny, m)
        The output row ``C_y``, or one row per output.
    name : str, optional
        A label used in plots and messages.

    Raises
    ------
    ValueError
        On a non-square or non-finite ``A``, or a ``B`` or ``C`` whose columns (rows) do
        not have ``m`` entries (the message names the matrix and its shape). (There is no
        function to evaluate, so no ``x_check``.)

    Notes
    -----
    The matrices are taken as fixed: :func:`nmpc_teach.predict` caches Ω of a linear
    model per horizon and checks against a private copy that ``A`` and ``B`` did not
    change in place.

    Examples
    --------
    The double integrator sampled at 0.1 with a zero-order hold:

    >>> import nmpc_teach as nt
    >>> m = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.005, 0.1], [1.0, 0.0])
    >>> m.step([0.0, 1.0], 2.0), m.output([0.3, 1.0])
    (array([0.11, 1.2 ]), 0.3)
    """

    def __init__(self, A, B, C, name="linear"):
        A = np.atleast_2d(np.asarray(A, dtype=float))
        m = A.shape[0]
        if A.shape != (m, m):
            raise ValueError(f"A must be square, got shape {A.shape}")
        B0 = np.asarray(B, dtype=float)
        if shape_ok(B0, m, "vector"):
            B = B0.reshape(m)
        elif B0.ndim == 2 and B0.shape[0] == m:
            B = B0
        else:
            raise ValueError(f"LinearModel: B must have {m} rows, shape ({m},) or ({m}, nu) "
                             f"(A is {m}x{m}: one row per state, one column per input), "
                             f"got shape {B0.shape}")
        C = np.asarray(C, dtype=float)
        if C.ndim > 2 or C.shape[-1:] != (m,):
            raise ValueError(f"LinearModel: C must have {m} columns, shape ({m},) or (ny, {m}) "
                             f"(A is {m}x{m}: one column per state), got shape {C.shape}")
        for nm, v in (("A", A), ("B", B)):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{nm} must be finite, got {v!r}")
        self.A, self.B = A, B
        zero = np.zeros(m)
        self._zero = zero
        super().__init__(_const(zero), _const(A), _const(B), C, m=m,
                         jacobian=lambda x, u: (A, B), name=name,
                         nu=1 if B.ndim == 1 else B.shape[1])
        self._channel_sources = {"nu": f"B has shape {B0.shape}", "ny": output_source(self.C)}
        self._b_word = "B"

    _checks_b = False

    def _functions_to_check(self, f, G, b):
        return []           # constants, checked above
    def coefficients(self, x):
        """``(0, A, B)`` (the same arrays every call)."""
        return self._zero, self._G(x), self._b(x)

    def symbolic_coefficients(self, x):
        """``(0, A, B)`` (see :meth:`Model.symbolic_coefficients`).

        Parameters
        ----------
        x : ndarray (m,) of object
            The state as symbols (not used).

        Returns
        -------
        f, G, b : ndarray
        """
        return self._zero, self.A, self.B


class StrictFeedbackModel(Model):
    """A strict-feedback model (form (2), Sections III-IV).

    .. math::  x_i(k+1) = f_i(x) + g_i(x)\\,x_{i+1}(k) + (L x)_i, \\quad i < m, \\qquad
               x_m(k+1) = f_m(x) + g_m(x)\\,u(k) + (L x)_m, \\qquad y = C x.

    Parameters
    ----------
    f : callable
        ``f(x) -> array (m,)``: the nonlinear free terms ``f_i``.
    g : callable
        ``g(x) -> array (m,)``: the channel coefficients ``g_1 ... g_m``.
    C : array_like, shape (m,)
        The output row.
    linear : array_like, shape (m, m), optional
        Constant linear couplings (the ``c_im x_m`` of form (2), the linear part of
        Example 1). They go into ``G``, not into ``f``, so that the predictor keeps
        the input's effect through them.
    jacobian : callable, optional
        Exact Jacobians of the step, see :class:`Model`.
    name : str, optional
        A label used in plots and messages.
    x_check : array_like (m,), optional
        The state at which the constructor evaluates ``f``, ``g`` (and ``jacobian``) once
        to check them (default zeros), see :class:`Model`.

    Raises
    ------
    ValueError
        When ``C`` is not one row of finite numbers, ``linear`` is not ``m x m``, or
        ``f``, ``g`` or ``jacobian`` evaluated at ``x_check`` raises, returns the wrong
        shape or a non-finite value (named, with the shapes).

    Notes
    -----
    :meth:`step` and :meth:`coefficients` call ``g`` once per state (``G`` and ``b`` both
    come from it). ``linear`` is stored as a read-only copy: :meth:`step` reuses ``G``
    while ``g(x)`` is bitwise unchanged, so ``L`` must not change in place (assigning a
    new array to ``model.linear`` is seen).
    """

    def __init__(self, f, g, C, linear=None, jacobian=None, name="strict-feedback", x_check=None):
        if np.ndim(C) == 2 and np.shape(C)[0] > 1:
            raise ValueError(f"StrictFeedbackModel is single-input single-output "
                             f"(the paper's chain, form (2)): C must be one row, "
                             f"got shape {np.shape(C)}; for several inputs or "
                             f"outputs write the model as Model(f, G, b, C)")
        C = as_output_row(C)
        m = C.size
        for nm, fn in (("f", f), ("g", g)):
            if not callable(fn):
                raise ValueError(f"{nm} must be a callable {nm}(x) -> array ({m},), got {fn!r}")
        L = np.zeros((m, m)) if linear is None else np.array(linear, dtype=float)   # a copy
        if L.shape != (m, m):
            raise ValueError(f"linear must have shape ({m}, {m}) "
                             f"(C has {m} entries: m={m} states), got shape {L.shape}")
        if not np.all(np.isfinite(L)):
            raise ValueError(f"linear must be finite, got {L!r}")
        L.flags.writeable = False          # G is cached on g(x) alone: L must not change
        self.linear = L
        self._fs, self._gs = f, g
        em = np.zeros(m)
        em[-1] = 1.0
        self._em = em
        self._Gb = (None, None, None, None)

        def G(x):
            return self._G_of(np.asarray(g(x), dtype=float).reshape(m))

        def b(x):
            return np.asarray(g(x), dtype=float).reshape(m)[-1] * em

        super().__init__(f, G, b, C, jacobian=jacobian, name=name, x_check=x_check, nu=1)
        self._channel_sources = {"nu": "form (2) has one input (b = g_m e_m)", "ny": "C is one row"}

    _checks_b = False

    def _functions_to_check(self, f, G, b):
        return [("f", self._fs, "vector"), ("g", self._gs, "vector")]     # G and b come from g

    def g(self, x):
        """The channel coefficients ``g_1(x) ... g_m(x)`` of form (2).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state ``x(k)``.

        Returns
        -------
        ndarray (m,)
        """
        return np.asarray(self._gs(x), dtype=float).reshape(self.m)

    def _G_of(self, gv):
        """``L + diag(g_1 … g_{m−1}, 1)`` for the channel coefficients ``gv``."""
        G = self.linear + 0.0              # a new array, each entry L_ij + 0.0 as in L + diag
        if self.m > 1:
            G.reshape(-1)[1::self.m + 1] = self.linear.diagonal(1) + gv[:-1]
        return G

    def _Gb_cached(self, gv):
        """``(G, b)`` for the channel coefficients ``gv``, reused while ``gv`` is bitwise
        the same and ``linear`` is the same (read-only) array (read-only arrays; for
        internal callers that do not modify them)."""
        key = gv.tobytes()
        last_key, last_L, G, b = self._Gb    # one attribute: read and replaced atomically
        if key != last_key or last_L is not self.linear:
            G, b = self._G_of(gv), gv[-1] * self._em
            G.flags.writeable = False
            b.flags.writeable = False
            self._Gb = (key, self.linear, G, b)
        return G, b

    def coefficients(self, x):
        """Return ``(f(x), G(x), b(x))`` at one state, with one call of ``g``."""
        gv = self.g(x)
        return self.f(x), self._G_of(gv), gv[-1] * self._em

    def shared_coefficients(self, x):
        """``(f(x), G(x), b(x))``, ``G`` and ``b`` cached and read-only (see
        :meth:`Model.shared_coefficients`)."""
        G, b = self._Gb_cached(self.g(x))
        return self.f(x), G, b

    def symbolic_coefficients(self, x):
        """``(f, L + superdiag(g_1 … g_{m−1}), g_m e_m)`` on symbols (see
        :meth:`Model.symbolic_coefficients`).

        Parameters
        ----------
        x : ndarray (m,) of object
            The state as symbols (or numbers).

        Returns
        -------
        f : ndarray (m,) of object
        G : ndarray (m, m) of object
        b : ndarray (m,) of object
        """
        m = self.m
        gv = np.asarray(self._gs(x), dtype=object).reshape(m)
        G = self.linear.astype(object)
        for i in range(m - 1):
            G[i, i + 1] = G[i, i + 1] + gv[i]
        return np.asarray(self._fs(x), dtype=object).reshape(m), G, gv[-1] * self._em.astype(object)

    def step(self, x, u):
        """One step of the model, with one call of ``g`` (see :meth:`Model.step`)."""
        x = self._state(x)
        G, b = self._Gb_cached(self.g(x))
        return self.f(x) + G @ x + b * float(u)


# CorrectedModel subclasses Model: its module imports this one, so it comes last
from .corrected_model import CorrectedModel  # noqa: E402
