"""The corrected model: a model with Section IV's offsets (and an output offset).

:meth:`nmpc_teach.Model.corrected` returns a :class:`CorrectedModel`: the nominal model with
the corrections ``Δf``, ``Δg`` of Assumption 1 held constant (what
:class:`~nmpc_teach.PastInformationCorrection` hands the predictor every step), and
optionally an output offset ``Δy`` (the textbook output disturbance of
:class:`~nmpc_teach.DisturbanceEstimator`).
"""

from __future__ import annotations

import numpy as np

from .models import Model

__all__ = ["CorrectedModel"]


class CorrectedModel(Model):
    """The model returned by :meth:`Model.corrected`: ``base`` with Section IV's offsets.

    ``f(x) = base.f(x) + Δf``, ``G(x) = base.G(x) + ΔG`` with ``ΔG = diag(Δg_1 … Δg_{m−1}, 1)``
    and ``b(x) = base.b(x) + Δb`` with ``Δb = Δg_m e_m`` (Assumption 1). The Jacobian is
    ``base``'s analytic one plus ``(ΔG, Δb)`` when ``base`` has one, else central finite
    differences of the corrected step. With an output offset ``Δy`` the output is
    ``y = C x + Δy`` (:meth:`output`; :func:`nmpc_teach.predict` adds it to every predicted
    output, eq. 6).

    It is one light object per correction (the correction of :func:`nmpc_teach.simulate`
    builds one every step): the constructor only stores the offsets, and :meth:`step` and
    :meth:`coefficients` evaluate ``base``'s coefficients once per call.

    Parameters
    ----------
    base : Model
        The nominal model (unchanged).
    delta_f, delta_g : ndarray, shape (m,)
        ``Δf`` and ``Δg``, already checked (use :meth:`Model.corrected` for checked input).
    delta_y : ndarray (ny,) or None
        The output offset ``Δy``, already checked; None: no offset.
    """

    def __init__(self, base, delta_f, delta_g, delta_y=None):
        m = base.m
        self.base = base
        self.m = m
        self.nu, self.ny = base.nu, base.ny
        self.C = base.C
        self.name = f"{base.name} (corrected)"
        self.delta_f = delta_f
        self.delta_g = delta_g
        self.delta_y = delta_y
        self.x_check = base.x_check
        self._channel_sources = getattr(base, "_channel_sources", {})
        self._b_word = getattr(base, "_b_word", "b(x)")
        self._dG = np.diag(delta_g[:-1], 1) if m > 1 else np.zeros((1, 1))
        db = np.zeros(m) if self.nu == 1 else np.zeros((m, self.nu))
        if self.nu == 1:
            db[-1] = delta_g[-1]
        self._db = db
        self._jacobian = self._corrected_jacobian if base.has_exact_jacobian else None
        self._shared = (None, None, None, None)     # base's shared G, b and G + ΔG, b + Δb

    def __reduce__(self):
        # pickled as its constructor's arguments (a run keeps one corrected model per step:
        # the ensembles' worker processes send them back); the rest is rebuilt from them
        return type(self), (self.base, self.delta_f, self.delta_g, self.delta_y)

    def f(self, x):
        """``base.f(x) + Δf``."""
        return self.base.f(x) + self.delta_f

    def G(self, x):
        """``base.G(x) + ΔG``."""
        return self.base.G(x) + self._dG

    def b(self, x):
        """``base.b(x) + Δb``."""
        return self.base.b(x) + self._db

    def coefficients(self, x):
        """``(f(x), G(x), b(x))`` from one evaluation of ``base``'s coefficients."""
        f, G, b = self.base.shared_coefficients(x)
        return f + self.delta_f, G + self._dG, b + self._db

    def shared_coefficients(self, x):
        """:meth:`coefficients` for a caller that only reads them (the predictor, once per
        horizon step): ``G + ΔG`` and ``b + Δb`` are read-only and reused while ``base``
        hands out the same shared ``G`` and ``b`` (the same sums, computed once)."""
        f, G, b = self.base.shared_coefficients(x)
        G_in, b_in, Gc, bc = self._shared
        if G is not G_in or b is not b_in:
            Gc, bc = G + self._dG, b + self._db
            if G.flags.writeable or b.flags.writeable:     # not base's cached arrays: no reuse
                return f + self.delta_f, Gc, bc
            Gc.flags.writeable = False
            bc.flags.writeable = False
            self._shared = (G, b, Gc, bc)
        return f + self.delta_f, Gc, bc

    def step(self, x, u):
        """One step of the corrected model (see :meth:`Model.step`)."""
        x = self._state(x)
        f, G, b = self.coefficients(x)
        return f + G @ x + (b * float(u) if self.nu == 1 else b @ self._input(u))

    def symbolic_coefficients(self, x):
        """``base``'s symbolic coefficients plus the offsets (see
        :meth:`Model.symbolic_coefficients`).

        Parameters
        ----------
        x : ndarray (m,) of object
            The state as symbols (or numbers).

        Returns
        -------
        f, G, b : ndarray of object
        """
        f, G, b = self.base.symbolic_coefficients(x)
        return f + self.delta_f, G + self._dG, b + self._db

    def output(self, x):
        """The output ``y = C x + Δy`` (``Δy = 0`` without an output offset).

        Parameters
        ----------
        x : array_like, shape (m,)
            The state.

        Returns
        -------
        float or ndarray (ny,)
        """
        y = super().output(x)
        if self.delta_y is None:
            return y
        return y + (float(self.delta_y[0]) if self.ny == 1 else self.delta_y)

    def _corrected_jacobian(self, x, u):
        A, B = self.base.jacobian(x, u)
        return A + self._dG, B + self._db
