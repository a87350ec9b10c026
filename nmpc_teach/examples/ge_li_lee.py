"""Example 2: the Ge-Li-Lee plant (15). To be written (issue 4)."""

__all__ = []
