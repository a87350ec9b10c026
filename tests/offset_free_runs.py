"""Example 2's short runs with each correction, shared by the two test modules that read them
(tests/test_studies_offset_free.py, tests/test_studies_alternatives.py): run once per process."""

import functools

from nmpc_teach.studies import offset_free

LABELS = ("none", "Sec. IV, Hh=1", "Sec. IV, Hh=5", "offset-free, gain 1", "offset-free, gain 0.3")


@functools.lru_cache(maxsize=1)
def example2_runs():
    """Eleven runs of 120 steps (the correction from step 60): every label in the unconstrained
    and the input-bounded case, and Section IV's bias-only ``Hh = 1`` (a tuple: read only)."""
    runs = [offset_free.correction_run(label, None, case, 120, 60)
            for case in ("unconstrained", "input") for label in LABELS]
    runs.append(offset_free.correction_run("Sec. IV, bias only, Hh=1", None, "unconstrained", 120, 60))
    return tuple(runs)
