"""Optional heavy packages, imported when first needed (not with ``nmpc_teach``)."""

from __future__ import annotations

import warnings

__all__ = ["import_do_mpc"]


def import_do_mpc():
    """do-mpc, imported without its notes on optional features it was installed without.

    Returns
    -------
    module
        ``do_mpc`` (1–2 s on its first import: the do-mpc controller and estimators call
        this when they are built).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        import do_mpc
    return do_mpc
