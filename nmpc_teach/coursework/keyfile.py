"""The answer key's format and its loader; the key itself is instructor material.

The key (solutions, equivalent and wrong answers, hidden tests) is a Python file outside the
package, ``instructors/key.py`` in the instructors' copy of the repository: a student who
installs ``nmpc_teach`` gets the format below and no answer. The file defines
``EXERCISES``, a list of :class:`Exercise`, and may define ``NOTEBOOKS``, the folder of the
notebooks it answers (default: ``notebooks/`` beside the key's folder, as in the repository).

:func:`load` reads such a file into a :class:`Key`.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Exercise", "Key", "KeyProblem", "load", "KEY_ENV"]

KEY_ENV = "NMPC_TEACH_KEY"
"""The environment variable that may name the key's file (``--key`` takes precedence)."""


class KeyProblem(ValueError):
    """The key cannot be found or read; the message says what is needed."""


@dataclass(frozen=True)
class Exercise:
    """One exercise cell of a notebook and its answers.

    Attributes
    ----------
    notebook : str
        File name of the notebook (``"01-predictor.ipynb"``).
    cell_id : str
        The id of the exercise's code cell.
    name : str
        The graded question's name (``"exercise_1"``), unique in its notebook.
    right : dict of str to str
        Answer variable -> Python source of a right value (the solution); a value that is a
        whole ``def`` block answers a function exercise (it replaces the cell's stub).
    equivalent : tuple of dict
        Right answers written another way; variables not named keep their right value.
    wrongs : tuple of (dict, str)
        Wrong values and a part of the message the visible check must print for them.
    test : str
        Source of the hidden test: one function whose parameters are the answer variables
        only (``my_*``): it rebuilds the exercise's system itself (imports the package, the
        exercise's parameters written out) and raises ``AssertionError`` for a wrong answer.
        The name ``VARIANT_SEED`` in it is replaced by the graded notebook's variant seed
        (``None`` without one), see :mod:`nmpc_teach.variants`.
    tolerance : str
        Why the test accepts what it accepts.
    points : int
        The exercise's points.
    variant : str
        Empty: the exercise is the same for everyone; else what a student's variant draws
        (its rule is :data:`nmpc_teach.variants.RULES`).
    same_for_all : str
        Why an exercise without a variant stays the same for everyone (a concept, a label).
    """

    notebook: str
    cell_id: str
    name: str
    right: dict
    equivalent: tuple
    wrongs: tuple
    test: str
    tolerance: str
    points: int = 1
    variant: str = ""
    same_for_all: str = ""

    @property
    def label(self):
        """``"01 exercise_1"``: the notebook's number and the exercise's name."""
        return f"{self.notebook[:2]} {self.name}"

    def hidden_test(self, seed=None):
        """The hidden test's source with the variant seed written in.

        Parameters
        ----------
        seed : int, optional
            The graded notebook's variant seed (None: no variant).

        Returns
        -------
        str
        """
        return self.test.replace("VARIANT_SEED", repr(None if seed is None else int(seed)))


@dataclass(frozen=True)
class Key:
    """A loaded answer key.

    Attributes
    ----------
    path : pathlib.Path
        The key's file.
    exercises : tuple of Exercise
        Every exercise, in the key's order.
    notebooks_folder : pathlib.Path
        The folder of the notebooks the key answers.
    """

    path: Path
    exercises: tuple
    notebooks_folder: Path

    def for_notebook(self, name):
        """The exercises of one notebook, in the key's order.

        Parameters
        ----------
        name : str
            The notebook's file name (``"01-predictor.ipynb"``).

        Returns
        -------
        list of Exercise
        """
        return [e for e in self.exercises if e.notebook == name]

    def notebooks(self):
        """The file names of the notebooks that have exercises, sorted."""
        return sorted({e.notebook for e in self.exercises})

    def by_stem(self, stem):
        """The notebook file name of an assignment.

        Parameters
        ----------
        stem : str
            The assignment's name, a notebook's stem (``"01-predictor"``).

        Returns
        -------
        str or None
            ``"01-predictor.ipynb"``, or None when the key has no such notebook.
        """
        return {Path(n).stem: n for n in self.notebooks()}.get(stem)


def _locate(path):
    if path is None:
        path = os.environ.get(KEY_ENV)
    if not path:
        raise KeyProblem("needs the answer key: --key PATH (instructors/key.py in the instructors' "
                        f"private copy of the repository) or the environment variable {KEY_ENV}")
    path = Path(path).expanduser().resolve()
    if path.is_dir():
        path = path / "key.py"
    if not path.is_file():
        raise KeyProblem(f"the answer key {str(path)!r} was not found")
    return path


def load(path=None, notebooks=None):
    """Read an answer key file.

    Parameters
    ----------
    path : str or path, optional
        The key's file (or its folder, holding ``key.py``); default: the environment variable
        :data:`KEY_ENV`.
    notebooks : str or path, optional
        The folder of the notebooks; default: the key's ``NOTEBOOKS``, else ``notebooks/``
        beside the key's folder.

    Returns
    -------
    Key

    Raises
    ------
    KeyProblem
        If no key is given, the file is missing, or it defines no list ``EXERCISES`` of
        :class:`Exercise`.
    """
    path = _locate(path)
    name = f"_nmpc_teach_key_{abs(hash(str(path)))}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module                    # dataclasses defined in the key need it
    try:
        spec.loader.exec_module(module)
    except Exception as err:
        raise KeyProblem(f"the answer key {str(path)!r} does not load: "
                         f"{type(err).__name__}: {err}") from err
    finally:
        sys.modules.pop(name, None)
    exercises = getattr(module, "EXERCISES", None)
    if (not isinstance(exercises, (list, tuple))
            or not all(isinstance(e, Exercise) for e in exercises)):
        raise KeyProblem(f"the answer key {str(path)!r} defines no list EXERCISES of Exercise")
    folder = notebooks or getattr(module, "NOTEBOOKS", None) or path.parent.parent / "notebooks"
    return Key(path, tuple(exercises), Path(folder).resolve())
