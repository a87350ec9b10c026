"""Test-suite set-up: fast mode for the notebooks, a headless matplotlib, and one folder
that every pytest-xdist worker of the session shares (the notebooks' one run each)."""

import os
import shutil
import tempfile

import pytest

# The notebooks run through nbmake in kernels that inherit this environment: they run
# their short (fast-mode) simulations unless NMPC_TEACH_FAST=0 is set explicitly.
os.environ.setdefault("NMPC_TEACH_FAST", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

#: The variable naming the session's shared folder (``tests/test_notebook_outputs.py``
#: keeps each notebook's executed run there, for its own checks and the site's build).
SHARED = "NMPC_TEACH_TEST_SHARED"


def pytest_configure(config):
    workerinput = getattr(config, "workerinput", None)
    if workerinput is not None and SHARED in workerinput:      # a pytest-xdist worker
        os.environ[SHARED] = workerinput[SHARED]
    else:                                                       # the session (or its controller)
        config._nmpc_teach_shared = tempfile.mkdtemp(prefix="nmpc-teach-session-")
        os.environ[SHARED] = config._nmpc_teach_shared


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """pytest-xdist: every worker gets the controller's shared folder."""
    node.workerinput[SHARED] = node.config._nmpc_teach_shared


def pytest_unconfigure(config):
    if getattr(config, "_nmpc_teach_shared", None):
        shutil.rmtree(config._nmpc_teach_shared, ignore_errors=True)


#: The suite's tiers by file: the quick loop is
#: ``pytest -m "not slow and not notebook and not site and not browser"``; a plain ``pytest``
#: (the README's command, CI's) runs every tier. Single slow tests elsewhere carry
#: ``@pytest.mark.slow`` in their own files.
TIERS = {
    "test_notebook_outputs.py": "notebook",   # every notebook run in a kernel, with its exercises
    "test_docs.py": "site",                   # the Sphinx build and its checks
    "test_browser.py": "browser",             # JupyterLab and the site in headless Chromium
}
SLOW_FILES = {"test_cli.py", "test_coursework_autograder.py"}   # figures --fast, otter's grading
#: Single tests of 10 s or more on a busy 2-core machine (each dashboard's every-extreme
#: smoke test, whole studies), by file and function name.
SLOW_TESTS = {
    "test_dashboard_correction.py": {"test_correction_dashboard_every_extreme"},
    "test_dashboard_alternatives.py": {"test_estimator_dashboard_every_extreme",
                                       "test_disturbance_dashboard_every_extreme"},
    "test_dashboard_linear_mpc.py": {"test_every_callback_at_the_ends_of_its_range"},
    "test_dashboard_observer.py": {"test_every_callback_at_the_extremes"},
    "test_dashboard_example2.py": {"test_example2_dashboard_every_extreme"},
    "test_dashboard_qp_plane.py": {"test_plane_dashboard_every_control_extreme"},
    "test_dashboard_full_nmpc.py": {"test_every_callback_at_the_extremes"},
    "test_dashboard_robot.py": {"test_every_callback_at_the_extremes"},
    "test_dashboard_predictor.py": {"test_predictor_dashboard_every_control_extreme"},
    "test_dashboard_mimo.py": {"test_every_callback_at_the_extremes"},
    "test_dashboard_base.py": {"test_full_run_runs_the_full_length_then_returns_to_the_window"},
    "test_studies_claims_map.py": {"test_claim_thresholds_locate_every_change_to_the_tolerance"},
    "test_studies_claims_scan.py": {"test_fine_scan_of_significance_agrees_with_a_uniform_scan_fast"},
    "test_studies_linear_comparison.py": {"test_example_comparisons_run_and_the_linearisation_matters"},
    "test_studies_example1.py": {"test_reproduce_writes_figures_and_returns_numbers"},
    "test_prose_read1.py": {"test_00_exercise_2_no_threshold_claimed_for_blend_1"},
}


def _tier_marks(items):
    for item in items:
        name = item.path.name
        if name in TIERS:
            item.add_marker(getattr(pytest.mark, TIERS[name]))
        if name in SLOW_FILES or getattr(item, "originalname", item.name) in SLOW_TESTS.get(name, ()):
            item.add_marker(pytest.mark.slow)


def pytest_collection_modifyitems(config, items):
    """The longest work first, so that pytest-xdist's workers finish together. pytest-xdist
    hands out the largest groups first (the site's, then the JupyterLab tests); then come
    the notebooks' runs (tests/test_notebook_outputs.py), then the rest, in order. The site's
    worker makes the runs from the last notebook down while the other asks from the first up
    (each run is made once: see run_notebook there)."""
    def rank(item):
        if item.path.name == "test_notebook_outputs.py" and getattr(item, "originalname", "") == \
                "test_notebook_shows_figures_and_tables_without_errors_and_exercise_checks_work":
            return 0
        group = item.get_closest_marker("xdist_group")
        return 3 if group is None else {"lab": 1, "site": 2}.get(group.args[0], 3)
    _tier_marks(items)
    items.sort(key=rank)
