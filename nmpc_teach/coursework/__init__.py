"""Coursework: the notebooks' exercises as assignments that grade themselves (otter-grader).

* :mod:`.keyfile`: the answer key's format (:class:`~.keyfile.Exercise`) and its loader. The
  key itself (solutions, hidden tests) is instructor material outside the package
  (``instructors/key.py`` in the instructors' copy of the repository);
* :mod:`.autograder`: writes otter-grader's master notebook from a notebook and the key and
  runs ``otter assign`` (student version, per student with a roster, and autograder);
* :mod:`.grading`: grades completed notebooks locally with otter's machinery (no server, no
  container): per-exercise feedback, a timeout per cell, a folder into one table.

This layer sits beside the command line (it imports blocks only: the variant helper): the
notebooks never import it, and it imports no study or dashboard.
"""

from . import autograder, grading, keyfile

__all__ = ["keyfile", "autograder", "grading"]
