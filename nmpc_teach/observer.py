"""Section III: the Newton observer (eq. 12-13). To be written (issue 3)."""

__all__ = ["NewtonObserver"]


class NewtonObserver:
    """Placeholder until issue 3 lands."""

    def __init__(self, *args, **kwargs):
        raise NotImplementedError("NewtonObserver is not written yet (issue 3)")
