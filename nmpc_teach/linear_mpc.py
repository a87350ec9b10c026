"""A linear MPC built with python-control, for comparison. To be written (issue 5)."""

__all__ = []
