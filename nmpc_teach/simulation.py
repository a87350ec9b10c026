"""Closed-loop simulation: plant → observer → correction → controller → plant.

The loop of :func:`simulate`, per step ``k``::

    y      = output(x) + noise                     # measure
    x_hat  = observer.update(y, u_prev)            # Section III (or x_hat = x)
    model  = correction.update(x_hat, u_prev, k)   # Section IV (or the nominal model)
    res    = controller.step(x_hat, u_prev, r(k+1..k+Hp), model=model)
    x      = plant(x, res.u, k)                    # the "actual plant" of Section V

Block protocols (any object with these methods can be swapped in):

* plant: an :class:`~nmpc_teach.Model` or a callable ``plant(x, u, k) -> x_next``;
* observer: ``update(y, u_prev) -> x_hat or None`` (None while it is starting up: the
  loop then holds the input ``u(k) = u(k−1)`` and records status ``"observer-startup"``);
* correction: ``update(x, u_prev, k) -> Model or None`` (None: use the controller's own);
* controller: the :class:`~nmpc_teach.controllers.base.Controller` protocol: ``Hp``,
  ``step(x, u_prev, reference, model=None) -> StepResult`` and ``reset()``.
"""

from __future__ import annotations

import inspect
import math
import os
import numbers

import numpy as np

from ._checks import (ArgumentTypeError, all_finite, as_input, as_int, as_real, as_scalar, as_state,
                      format_vector)
from .controllers import check_controller
from .models import Model
from .simulation_result import VIOLATION_SIGNALS, SimulationResult  # noqa: F401  (its home)

__all__ = ["simulate", "SimulationResult", "SimulationStopped", "progress_bar", "reference_window",
           "DivergenceGuard", "check_plant"]


def progress_bar(iterable=None, **kwargs):
    """tqdm's progress bar (the notebook widget in a kernel), or none at all when
    ``NMPC_TEACH_PROGRESS`` is set to a false value.

    A bar left in a stored or rendered output is residue (``simulate: 0%| | 0/6000``):
    the documentation build sets ``NMPC_TEACH_PROGRESS=0`` so that the executed notebooks
    keep none; in JupyterLab the bars show as usual.

    Parameters
    ----------
    iterable : iterable, optional
        What to iterate over (``None`` for a bar updated by hand).
    **kwargs
        Passed to ``tqdm.auto.tqdm`` (``desc``, ``disable``, ``leave``, ...); ``disable``
        is forced to True when ``NMPC_TEACH_PROGRESS`` is false.

    Returns
    -------
    tqdm.auto.tqdm
        The bar (disabled ones iterate as the plain iterable).
    """
    from tqdm.auto import tqdm
    if os.environ.get("NMPC_TEACH_PROGRESS", "1").strip().lower() in ("", "0", "false", "no"):
        kwargs["disable"] = True
    return tqdm(iterable, **kwargs)


def reference_window(reference, k, Hp):
    """``r(k+1) ... r(k+Hp)`` from a callable ``r(k)`` or an array (held at its last value).

    Parameters
    ----------
    reference : callable or array_like
        ``r(k)`` as a function of the step, or its samples.
    k : int
        The current step.
    Hp : int
        The prediction horizon.

    Returns
    -------
    ndarray (Hp,)
        The reference Υ of eq. (7) at step ``k``.

    Raises
    ------
    ValueError
        If ``Hp`` is not an integer ≥ 1, ``k`` not an integer ≥ 0, an array ``reference``
        is empty, not 1-D or not finite, or a callable one returns anything but one finite
        number.
    """
    Hp = as_int(Hp, "Hp", minimum=1)
    k = as_int(k, "k", minimum=0)
    if callable(reference):
        return _callable_window(reference, k, Hp)
    r = _reference_array(reference)
    idx = np.minimum(np.arange(k + 1, k + Hp + 1), r.size - 1)
    return r[idx]


def _reference_array(reference):
    """An array ``reference`` as a non-empty 1-D float array of finite numbers."""
    try:
        r = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"reference must be a callable r(k) or an array of numbers, "
                                f"got {reference!r}") from None
    if r.ndim == 2 and r.shape[1] == 1:      # (steps, ny) with one output
        r = r[:, 0]
    if r.ndim > 1 or r.size == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"reference must be a non-empty 1-D array of finite numbers, got shape "
                         f"{r.shape}: {reference!r}")
    return r.reshape(-1)


def _reference_value(reference, k):
    """``reference(k)`` of a callable reference as one finite float (the per-step path:
    one conversion and one finiteness test per value)."""
    v = reference(k)
    try:
        val = (float(v) if isinstance(v, numbers.Real)
               else float(np.asarray(v, dtype=float).reshape(())))
    except (TypeError, ValueError):
        raise ValueError(f"reference(k) must return one number, got {v!r} at k={k}") from None
    if not math.isfinite(val):
        raise ValueError(f"reference(k) returned a non-finite value {v!r} at k={k}")
    return val


def _callable_window(reference, k, Hp):
    return np.array([_reference_value(reference, k + j) for j in range(1, Hp + 1)])


def check_plant(plant, name="plant"):
    """Refuse a plant that cannot be called as ``plant(x, u, k)``.

    A :class:`~nmpc_teach.Model` always fits. For any other callable the signature is read
    (:func:`inspect.signature`) and must accept three positional arguments (a state, an
    input and the step ``k``); a callable whose signature cannot be read is accepted here
    and checked at its first call (see :func:`simulate`).

    Parameters
    ----------
    plant : object
        The candidate plant.
    name : str
        Its name in the error message.

    Returns
    -------
    object
        ``plant``, unchanged.

    Raises
    ------
    ValueError
        If ``plant`` is not callable, or its signature does not accept ``(x, u, k)``.
    """
    if isinstance(plant, Model):
        return plant
    if not callable(plant):
        raise ValueError(f"{name} must be a Model or a callable plant(x, u, k), got {plant!r}")
    try:
        sig = inspect.signature(plant)
    except (TypeError, ValueError):      # a builtin or extension callable: checked when called
        return plant
    try:
        sig.bind(None, None, None)
    except TypeError:
        pass
    else:
        return plant
    try:
        sig.bind(None, None)
        advice = ": add the step k (e.g. lambda x, u, k: ...), even if unused"
    except TypeError:
        advice = ", which does not accept the three arguments x, u, k"
    raise ValueError(f"{name} must be callable as plant(x, u, k) -> x(k+1) (state, input, step); "
                     f"{_callable_name(plant)} has the signature {sig}{advice}")


def _callable_name(fn):
    return getattr(fn, "__qualname__", None) or type(fn).__name__


def _plant_call_error(plant, exc, k):
    """The ValueError for a TypeError raised by the call ``plant(x, u, k)`` itself (the
    arguments did not bind), not from inside the plant."""
    return ValueError(f"plant must be callable as plant(x, u, k) -> x(k+1) (state, input, step); "
                      f"calling {_callable_name(plant)} that way at step {k} "
                      f"raised TypeError: {exc}")


def _check_dimensions(m, cmodel, observer, correction):
    """The blocks of the loop must agree on the state dimension ``m``."""
    cm = getattr(cmodel, "m", None)
    om = getattr(getattr(observer, "model", None), "m", None)
    rm = getattr(getattr(correction, "model", None), "m", None)
    if observer is None and cm is not None and cm != m:
        raise ValueError(f"controller.model has m={cm} states but the plant (x0) has {m}")
    if om is not None and cm is not None and om != cm:
        raise ValueError(f"observer.model has m={om} states but controller.model has {cm}")
    if rm is not None and cm is not None and rm != cm:
        raise ValueError(f"correction.model has m={rm} states but controller.model has {cm}")


def simulate(plant, controller, reference, steps, x0, u0=0.0, observer=None, correction=None,
             output=None, noise_std=0.0, seed=0, ts=1.0, progress=False):
    """Run the closed loop for ``steps`` samples and record every signal.

    One loop for any numbers of inputs and outputs (the controller model's ``nu``, ``ny``):
    with one of each ``y``, ``u``, ``r`` are floats per step and the result's arrays 1-D.

    Parameters
    ----------
    plant : Model or callable
        The "actual plant": a :class:`~nmpc_teach.Model` or ``plant(x, u, k) -> x_next``
        (time-varying plants, as in Section V, use ``k``).
    controller : NMPC or compatible
        See the module docstring for the protocol.
    reference : callable or array_like
        ``r(k)`` as a function of the step, or an array (held at its last value beyond
        its end). With ``ny`` outputs: a callable ``r(k) -> (ny,)``, an array ``(ny,)``
        (constant) or ``(steps, ny)`` (one row per step).
    steps : int
        Number of samples, ≥ 1.
    x0, u0 : array_like (m,), float or array_like (nu,)
        The plant state ``x(0)`` and the input ``u(−1)`` before the first step.
    observer : object, optional
        ``update(y, u_prev) -> x_hat or None``. Without one, the controller gets ``x``.
    correction : object, optional
        ``update(x_hat, u_prev, k) -> Model or None``.
    output : callable, optional
        ``output(x) -> y``; default: ``plant.output`` for a Model, else
        ``controller.model.output``.
    noise_std, seed : float, int
        White Gaussian noise on each measured output: its standard deviation and seed.
    ts : float
        Sampling period, used only for the time axis ``t``.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    SimulationResult
        Every signal of the run.

    Notes
    -----
    **A run that stops keeps its steps.** When the plant state becomes non-finite, or a
    block (the controller, observer, correction, the plant or the output map) raises during
    the run, :func:`simulate` raises, and the error carries the run so far as ``.result``:
    a :class:`SimulationResult` of the steps ``0 … k`` (``k`` the step that stopped it), whose
    last ``status`` says where and why (``"stopped: …"``), ``ok`` False there, and ``NaN``
    where the step did not get that far (the input when the controller raised, the next
    state when the plant did). A non-finite state raises :class:`SimulationStopped` (a
    ``FloatingPointError``) whose message names :class:`DivergenceGuard`, the plant
    wrapper that holds the state instead so that the run goes on to its end; any other
    error is re-raised as it is (its type unchanged), with ``.result`` and a note added.

    Raises
    ------
    ValueError
        On bad arguments, each named: ``steps``, ``ts``, ``noise_std``, ``x0``, ``u0`` or the
        reference of the wrong kind, shape or sign; a plant not callable as ``plant(x, u, k)``
        (:func:`check_plant`); a block without its protocol's methods; blocks whose models
        disagree on ``m``. During the run (the step named): a plant state of the wrong
        shape, an output or a callable reference's ``r(k)`` that is not ``ny`` finite numbers.
    SimulationStopped
        When the plant state becomes non-finite (the step named; ``.result``: see Notes).

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> mpc = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3, Q=1.0, R=0.1, u_min=-1, u_max=1))
    >>> result = nt.simulate(model, mpc, 1.0, 60, np.zeros(2))
    >>> result.y.shape, bool(result.ok.all()), bool(result.rms_error(start=40) < 0.01)
    ((60,), True, True)
    """
    steps = _check_steps(steps)
    _check_blocks(plant, controller, observer, correction, output, noise_std, ts)
    x, u_prev, (m, nu, ny), output = _start(plant, controller, x0, u0, observer, correction, output)
    window, now = _reference_functions(reference, steps, controller.Hp, ny)
    rng = np.random.default_rng(seed)
    rec = _Record(steps, m, nu, ny)
    rec.x[0] = x
    it = progress_bar(range(steps), desc="simulate", leave=False) if progress else range(steps)
    where = {"k": 0, "stage": "the output map"}
    try:
        _loop(it, plant, controller, observer, correction, output, x, u_prev, window, now, rng,
              noise_std, rec, (m, nu, ny), where)
    except Exception as exc:
        _record_stop(exc, rec, ts, where)
        raise
    return rec.result(ts)


def _record_stop(exc, rec, ts, where):
    """Attach the run up to the step that stopped it to ``exc`` (see :func:`simulate`'s Notes)."""
    k = where["k"]
    if isinstance(exc, SimulationStopped):
        rec.x[k + 1] = exc.state
        exc.result = rec.stopped(ts, k, f"stopped: {exc.reason}")
        exc.step = k
        return
    stage = where["stage"]
    _keep_run(exc, rec.stopped(ts, k, f"stopped: {stage} raised {type(exc).__name__}: "
                                      f"{_first_line(exc)}"), k, stage)


def _loop(it, plant, controller, observer, correction, output, x, u_prev, window, now, rng,
          noise_std, rec, sizes, where):
    """The closed loop of :func:`simulate`, step by step into ``rec``; ``where`` holds the
    step and the block running (what a stopped run reports)."""
    m, nu, ny = sizes
    for k in it:
        where["k"] = k
        where["stage"] = "the output map"
        y = _measure(output, x, ny, k)                                   # measure
        if noise_std > 0:
            y = y + rng.normal(0.0, noise_std, size=None if ny == 1 else ny)
        where["stage"] = "the reference"
        rec.y[k], rec.r[k] = y, now(k)
        where["stage"] = "the observer"
        xh = observer.update(y, u_prev) if observer is not None else x   # observe (Sec. III)
        if xh is None:                   # the observer is starting up: hold the input
            u, du, st, good, sl = u_prev, _zero(nu), "observer-startup", False, 0.0
        else:
            rec.x_hat[k] = xh
            where["stage"] = "the correction"
            mdl = correction.update(xh, u_prev, k) if correction is not None else None   # Sec. IV
            rec.models[k] = mdl
            where["stage"] = "the controller"
            res = controller.step(xh, u_prev, window(k), **({} if mdl is None else {"model": mdl}))
            u, du = _per_channel(res.u, nu), _per_channel(res.du, nu)
            st, good, sl = str(res.status), bool(res.ok), float(getattr(res, "slack", 0.0))
        rec.u[k], rec.du[k], rec.slack[k] = u, du, sl
        rec.status[k], rec.ok[k] = st, good
        where["stage"] = "the plant"
        x = _plant_step(plant, x, u, k, m)                               # the actual plant
        rec.x[k + 1] = x
        u_prev = u


class SimulationStopped(FloatingPointError):
    """The plant state became non-finite during :func:`simulate`; the run so far is kept.

    Raised instead of returning (so that a blown-up run is never taken for a finished
    one); ``result`` holds every step up to the one that stopped it, whose status says
    where and why. Wrap the plant in :class:`DivergenceGuard` to hold the state instead
    and run to the end.

    Parameters
    ----------
    message : str
        What happened (the step and the state).
    state : ndarray (m,)
        The non-finite state the plant returned.

    Attributes
    ----------
    result : SimulationResult
        The steps ``0 … step`` (set by :func:`simulate`).
    step : int
        The step ``k`` whose plant step ``x(k+1)`` was not finite.
    state : ndarray (m,)
        That state.
    reason : str
        The message's first clause (the step and the state), the last step's status.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    >>> mpc = nt.NMPC(model, nt.MPCSettings(Hp=10, Hu=3))
    >>> def plant(x, u, k):
    ...     return np.full(2, np.inf) if k == 5 else model.step(x, u)
    >>> try:
    ...     nt.simulate(plant, mpc, 1.0, 20, np.zeros(2))
    ... except nt.SimulationStopped as err:
    ...     stopped = err
    >>> stopped.step, stopped.result.y.shape, stopped.result.status[-1][:45]
    (5, (6,), 'stopped: the plant state became non-finite at')
    """

    def __init__(self, message, state):
        super().__init__(message)
        self.reason = message.split(";")[0]          # the step's status: what happened, where
        self.state = np.asarray(state, dtype=float)
        self.result = None
        self.step = None


def _first_line(exc):
    """An exception's message, one line of at most 200 characters (for a status)."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return text if len(text) <= 200 else text[:197] + "..."


def _keep_run(exc, result, k, stage):
    """Attach the run so far to an exception raised inside the loop (``.result``), and say
    so in a note; an exception that takes no attribute is left as it is."""
    try:
        exc.result = result
    except (AttributeError, TypeError):   # pragma: no cover - a built-in without __dict__
        return
    if hasattr(exc, "add_note"):
        exc.add_note(f"simulate: {stage} raised at step {k}; the run up to it is in this "
                     f"exception's .result (SimulationResult of {k + 1} steps, "
                     f"the last one's status says why)")


def _check_blocks(plant, controller, observer, correction, output, noise_std, ts):
    """The loop's blocks and options: each with its protocol, each bad one named."""
    as_real(noise_std, "noise_std")
    if not noise_std >= 0:
        raise ValueError(f"noise_std must be ≥ 0, got {noise_std!r}")
    as_real(ts, "ts", positive=True)
    check_controller(controller)
    for name, block in (("observer", observer), ("correction", correction)):
        if block is not None and not callable(getattr(block, "update", None)):
            raise ValueError(f"{name} must be None or have an update(...) method, got {block!r}")
    check_plant(plant)
    if output is not None and not callable(output):
        raise ValueError(f"output must be None or a callable output(x) -> y, got {output!r}")


def _start(plant, controller, x0, u0, observer, correction, output):
    """``x(0)``, ``u(−1)``, ``(m, nu, ny)`` and the output map of a run: ``nu``, ``ny`` from the
    controller's model (else the plant's), ``u(−1)`` a float with one input."""
    cmodel = getattr(controller, "model", None)
    m = (plant.m if isinstance(plant, Model) else cmodel.m)
    x = as_state(x0, m, "x0")
    io = cmodel if isinstance(cmodel, Model) else plant
    nu, ny = getattr(io, "nu", 1), getattr(io, "ny", 1)
    u_prev = as_scalar(u0, "u0") if nu == 1 else as_input(u0, nu, "u0")
    _check_dimensions(m, cmodel, observer, correction)
    if output is None:
        output = plant.output if isinstance(plant, Model) else cmodel.output
    return x, u_prev, (m, nu, ny), output


def _check_steps(steps):
    """``steps`` as a positive int (a bool, a fraction or a non-number refused by name)."""
    if isinstance(steps, (bool, np.bool_)) or not isinstance(steps, numbers.Real) \
            or not math.isfinite(steps) or int(steps) != steps or int(steps) < 1:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    return int(steps)


def _zero(n):
    """No move: ``0.0`` for one channel, zeros ``(n,)`` for several."""
    return 0.0 if n == 1 else np.zeros(n)


def _per_channel(v, n):
    """A controller's ``u`` or ``Δu`` as the loop carries it: a float for one channel, an
    array ``(n,)`` for several."""
    return float(v) if n == 1 else np.asarray(v, dtype=float).reshape(n)


class _Record:
    """The arrays one run fills, one row per step (``(steps, n)`` per channel), and the
    :class:`SimulationResult` made of them (1-D where there is one channel)."""

    def __init__(self, steps, m, nu, ny):
        self.nu, self.ny = nu, ny
        self.x = np.full((steps + 1, m), np.nan)     # NaN: not reached (a run that stopped)
        self.x_hat = np.full((steps, m), np.nan)
        self.y, self.r = np.full((steps, ny), np.nan), np.full((steps, ny), np.nan)
        self.u, self.du = np.full((steps, nu), np.nan), np.full((steps, nu), np.nan)
        self.slack = np.full(steps, np.nan)
        self.status = np.empty(steps, dtype=object)
        self.ok = np.zeros(steps, dtype=bool)
        self.models = [None] * steps

    def result(self, ts, n=None):
        """The :class:`SimulationResult` of the first ``n`` steps (all by default)."""
        n = self.slack.size if n is None else n

        def squeeze(a):
            return a[:n, 0] if a.shape[1] == 1 else a[:n]
        return SimulationResult(np.arange(n) * ts, self.x[:n + 1], self.x_hat[:n], squeeze(self.y),
                                squeeze(self.u), squeeze(self.du), squeeze(self.r), self.status[:n],
                                self.ok[:n], self.slack[:n], self.models[:n])

    def stopped(self, ts, k, status):
        """The steps ``0 … k`` of a run that stopped at step ``k``, its status there set."""
        self.status[k], self.ok[k] = status, False
        return self.result(ts, k + 1)


def _measure(output, x, ny, k):
    """``y(k) = output(x)``: one finite float (``ny = 1``) or ``ny`` finite numbers."""
    if ny == 1:
        try:
            y = float(output(x))
        except (TypeError, ValueError):
            raise ValueError(f"output(x) must return one number (SISO) at step {k}, "
                             f"got {output(x)!r}") from None
        if not math.isfinite(y):
            raise ValueError(f"output(x) returned a non-finite y={y!r} at step {k}, x={x!r}")
        return y
    y = np.asarray(output(x), dtype=float).reshape(-1)
    if y.shape != (ny,) or not all_finite(y):
        raise ValueError(f"output(x) must return {ny} finite numbers (one per output) at step {k}, "
                         f"got {y!r}")
    return y


def _plant_step(plant, x, u, k, m):
    """``x(k+1) = plant(x, u, k)``, checked: shape ``(m,)`` and finite."""
    try:
        xn = plant(x, u, k)
    except TypeError as exc:
        if k == 0 and exc.__traceback__.tb_next is None:   # by the call itself: the arguments
            raise _plant_call_error(plant, exc, k) from None         # did not bind
        raise
    try:
        x = np.asarray(xn, dtype=float).reshape(m)
    except (TypeError, ValueError):
        raise ValueError(f"plant(x, u, k) must return a state of shape ({m},), got {xn!r} "
                         f"at step {k}") from None
    if not all_finite(x):
        raise SimulationStopped(f"the plant state became non-finite at step {k}: "
                                f"x({k + 1})={format_vector(x)} "
                                f"(u={format_vector(u)}); the run up to it is in this error's "
                                f".result; to hold "
                                f"the state instead and run on, wrap the plant: "
                                f"simulate(nmpc_teach.DivergenceGuard(plant, limit=...), ...)", x)
    return x


def _reference_functions(reference, steps, Hp, ny):
    """``(window, now)``: ``window(k)`` the reference ``r(k+1) … r(k+Hp)`` handed to the
    controller (``(Hp,)``, or ``(Hp, ny)`` with several outputs) and ``now(k) = r(k)``."""
    if ny > 1:
        r_of = _channel_reference(reference, ny)
        return (lambda k: np.array([r_of(k + j) for j in range(1, Hp + 1)])), r_of
    if callable(reference):
        return ((lambda k: _callable_window(reference, k, Hp)),
                (lambda k: _reference_value(reference, k)))
    # the same values as reference_window, from one padded array
    r = _reference_array(reference)
    padded = r[np.minimum(np.arange(steps + Hp + 1), r.size - 1)]
    return (lambda k: padded[k + 1:k + Hp + 1].copy()), (lambda k: float(padded[k]))


def _channel_reference(reference, ny):
    """A reference of ``ny`` outputs as a callable ``k -> r(k)`` of shape ``(ny,)``: from a
    callable (checked at each call), an array ``(ny,)`` (constant) or ``(N, ny)`` (one row
    per step, held at its last row); another shape or a non-finite entry is refused."""
    if callable(reference):
        def value(k):
            v = np.asarray(reference(k), dtype=float)
            if v.shape != (ny,) or not all_finite(v):
                raise ValueError(f"reference(k) must return {ny} finite numbers (one per output), "
                                 f"got {v!r} at k={k}")
            return v
        return value
    try:
        r = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"reference must be a callable r(k) or numbers, "
                         f"got {reference!r}") from None
    if r.shape == (ny,):
        r = r[None, :]
    if r.ndim != 2 or r.shape[1] != ny or r.shape[0] == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"reference must have shape (ny,)=({ny},) or (steps, ny)=(N, {ny}), "
                         f"finite, got shape {r.shape}")
    last = r.shape[0] - 1
    return lambda k: r[min(k, last)]


class DivergenceGuard:
    """Wrap a plant; once ``‖x‖_inf`` (or ``|u|``) exceeds ``limit``, stop moving (hold the state).

    A closed loop that goes unstable would otherwise run into floating-point overflow (and
    :func:`simulate` would stop at the first non-finite state, raising
    :class:`SimulationStopped` with the steps so far). Use it as
    ``simulate(DivergenceGuard(plant, limit=1e3), controller, ...)``: the run then goes
    to its end. ``diverged_at`` is the first
    step whose input or next state crossed the limit (None if none); a study can then blank
    every signal after it (NaN, as :func:`nmpc_teach.studies.example1.run_example1` does), so
    metrics over the run are NaN and a diverged run cannot pass for a tracking one.

    Parameters
    ----------
    plant : callable
        The wrapped plant ``plant(x, u, k) -> x_next`` (a Model or a callable).
    limit : float
        The bound on ``‖x‖_inf`` and on ``|u|`` (positive).

    Attributes
    ----------
    diverged_at : int or None
        The step at which the limit was first crossed.

    Examples
    --------
    >>> import numpy as np, nmpc_teach as nt
    >>> guard = nt.DivergenceGuard(lambda x, u, k: 10.0 * np.asarray(x), limit=1e3)
    >>> x = np.ones(2)
    >>> for k in range(5):
    ...     x = guard(x, 0.0, k)
    >>> guard.diverged_at, x.tolist()
    (3, [1000.0, 1000.0])
    """

    def __init__(self, plant, limit=1e3):
        if not (np.isfinite(limit) and limit > 0):
            raise ValueError(f"limit must be a positive number, got {limit!r}")
        check_plant(plant)
        self.plant, self.limit, self.diverged_at = plant, float(limit), None

    def __call__(self, x, u, k=None):
        """One step of the wrapped plant, or ``x`` itself once the limit was crossed.

        Parameters
        ----------
        x : array_like (m,)
            The state ``x(k)``.
        u : float or array_like (nu,)
            The input ``u(k)``.
        k : int, optional
            The step (recorded in ``diverged_at``).

        Returns
        -------
        ndarray (m,)
            ``plant(x, u, k)``; ``x`` unchanged when ``u`` or that next state is not finite
            or exceeds ``limit``, and at every step after that.
        """
        if self.diverged_at is not None:
            return np.asarray(x, dtype=float)
        if not np.all(np.isfinite(u)) or np.max(np.abs(u)) > self.limit:     # u: a float or (nu,)
            self.diverged_at = k
            return np.asarray(x, dtype=float)
        xn = np.asarray(self.plant(x, u, k), dtype=float)
        if not np.all(np.isfinite(xn)) or np.max(np.abs(xn)) > self.limit:
            self.diverged_at = k
            return np.asarray(x, dtype=float)
        return xn
