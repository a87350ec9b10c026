"""Example 1: the one-link flexible-joint robot. To be written (issue 3)."""

__all__ = []
