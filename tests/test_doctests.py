"""The examples in the package's docstrings run and print what they say."""

import doctest
import importlib
import pkgutil

import pytest

import nmpc_teach

MODULES = sorted(["nmpc_teach"] + [m.name for m in pkgutil.walk_packages(nmpc_teach.__path__, "nmpc_teach.")
                                   if not m.name.endswith("__main__")])


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             report=True, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} docstring examples of {name} failed"


def test_some_examples_exist():
    attempted = sum(doctest.testmod(importlib.import_module(n), report=False).attempted for n in MODULES)
    assert attempted >= 5


FIRST_NAMES = ("Model", "LinearModel", "MPCSettings", "NMPC", "predict", "simulate", "SimulationResult",
               "NewtonObserver", "PastInformationCorrection", "DisturbanceEstimator")


@pytest.mark.parametrize("name", FIRST_NAMES)
def test_the_names_a_student_meets_first_have_examples(name):
    """Each has an Examples section with code, in its own docstring, that the run above executes."""
    obj = getattr(nmpc_teach, name)
    assert "Examples\n" in obj.__doc__, f"{name} has no Examples section"
    own = [t for t in doctest.DocTestFinder(recurse=False).find(obj, name) if t.examples]
    assert own, f"{name}'s Examples hold no code"
