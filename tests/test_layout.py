"""The package's layers: blocks ← examples ← studies ← dashboards ← notebooks and the CLI
(coursework, the key's format, the assignments and the grader the CLI calls, sits beside it and
imports blocks only; the answer key itself is not in the package: ``instructors/key.py``).

Read from the source (``ast``), so a forbidden import fails here even if nothing runs it.
"""

import ast
import json
import re
from pathlib import Path

import pytest

import nmpc_teach

PKG = Path(nmpc_teach.__file__).resolve().parent
LAYERS = {"blocks": 0, "examples": 1, "studies": 2, "dashboards": 3, "coursework": 4, "cli": 5}
BLOCKS = {"models", "predictor", "settings", "qp", "controllers", "observer", "correction", "simulation",
          "simulation_result",
          "analysis", "_checks", "_optional", "check", "exercises", "disturbance", "enumeration", "estimators",
          "corrected_model", "variants", "channels"}


def _layer(module):
    """``nmpc_teach.x.y`` -> its layer name."""
    parts = module.split(".")[1:]
    if not parts:
        return "package"
    if parts[0] in ("examples", "studies", "dashboards", "coursework"):
        return parts[0]
    if parts[0] == "__main__":
        return "cli"
    assert parts[0] in BLOCKS, f"{module}: a top-level module that is not a block of the paper"
    return "blocks"


def _modules():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path


def _imports(module, path):
    """``(imported nmpc_teach module, line, at module level)`` for every import in the file."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] if node.module else [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if name == "nmpc_teach" or name.startswith("nmpc_teach."):
                yield name, node.lineno, id(node) in top


MODULES = list(_modules())


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_imports_point_down(module, path):
    here = _layer(module)
    if here == "package":
        return
    for target, line, _ in _imports(module, path):
        if target == "nmpc_teach":
            continue
        there = _layer(target)
        if there == "package":
            continue
        assert LAYERS[there] <= LAYERS[here], \
            f"{module} (a module of the {here} layer) imports {target} ({there}) at line {line}"


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_no_function_level_imports_of_the_package(module, path):
    inner = [(t, line) for t, line, top in _imports(module, path) if not top]
    assert not inner, f"{module} imports {inner} inside a function: import at module level"


@pytest.mark.parametrize("module", ["nmpc_teach.dashboards." + p.stem
                                    for p in sorted((PKG / "dashboards").glob("*.py"))
                                    if p.stem != "__init__"])
def test_dashboard_modules_hold_dashboards_only(module):
    """A dashboard module defines its Dashboard (a layout and a draw), no study function."""
    path = PKG / "dashboards" / (module.rsplit(".", 1)[1] + ".py")
    tree = ast.parse(path.read_text())
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")]
    classes = [n for n in tree.body if isinstance(n, ast.ClassDef)]
    assert not functions, f"{module} defines study functions {functions}: they belong in studies/"
    assert classes and all(any(getattr(b, "id", None) == "Dashboard" for b in c.bases) for c in classes)


MAX_LINES = 700


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_modules_stay_small(module, path):
    """One size limit for every module of the package: a module past it holds two subjects."""
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{module} has {n} lines (limit {MAX_LINES}): split it by subject"


STUDIES = [(m, p) for m, p in MODULES if m.startswith("nmpc_teach.studies.")]


def _defined(tree):
    """The names a module's own top-level statements bind (def, class, assignment)."""
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                names |= {n.id for n in ast.walk(t) if isinstance(n, ast.Name)}
    return names


def _all(tree):
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__"
                                                for t in node.targets):
            return ast.literal_eval(node.value)
    return []


@pytest.mark.parametrize("module, path", STUDIES, ids=[m for m, _ in STUDIES])
def test_no_study_re_exports_another(module, path):
    """A study's ``__all__`` names only what it defines: each name is read from one module."""
    tree = ast.parse(path.read_text())
    stars = [n.module for n in tree.body if isinstance(n, ast.ImportFrom)
             and any(a.name == "*" for a in n.names)]
    assert not stars, f"{module} imports * from {stars}"
    foreign = sorted(set(_all(tree)) - _defined(tree))
    assert not foreign, f"{module} exports {foreign}, defined elsewhere: import them from there"


def _from_other_studies(tree):
    """The names a study imports from another study module (``from .x import name``)."""
    return {a.asname or a.name for n in tree.body if isinstance(n, ast.ImportFrom)
            and n.level == 1 and n.module for a in n.names}


def _trees(path):
    """The syntax trees of a file: a notebook's code cells, a script and its string constants
    that are code (the key's hidden tests)."""
    text = path.read_text(encoding="utf-8")
    sources = ([c["source"] if isinstance(c["source"], str) else "".join(c["source"])
                for c in json.loads(text)["cells"] if c["cell_type"] == "code"]
               if path.suffix == ".ipynb" else [text])
    trees = []
    for source in sources:
        try:
            tree = ast.parse(source)
        except SyntaxError:
            continue
        trees.append(tree)
        trees += [ast.parse(c.value) for c in ast.walk(tree) if isinstance(c, ast.Constant)
                  and isinstance(c.value, str) and "from nmpc_teach.studies import" in c.value
                  and _parses(c.value)]
    return trees


def _parses(source):
    try:
        ast.parse(source)
    except SyntaxError:
        return False
    return True


_USERS = [*sorted((PKG.parent / "notebooks").glob("*.ipynb")),
          *sorted((PKG.parent / "tests").glob("*.py")), PKG.parent / "instructors" / "key.py",
          *sorted((PKG.parent / "benchmarks").glob("*.py"))]


@pytest.mark.parametrize("path", _USERS, ids=lambda p: p.name)
def test_a_study_name_is_read_from_the_study_that_defines_it(path):
    """``alias.name`` where ``alias`` is a study (``from nmpc_teach.studies import x as
    alias``) names what ``x`` defines: never what it imports from another study, never a name
    it does not have."""
    if not path.exists():
        pytest.skip(f"{path.name} is not in this checkout")
    wrong, trees, aliases = set(), _trees(path), {}
    for tree in trees:                  # a notebook imports in one cell, uses in others
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "nmpc_teach.studies":
                for a in node.names:
                    source = PKG / "studies" / f"{a.name}.py"
                    if source.exists():
                        study = ast.parse(source.read_text())
                        bound = _defined(study) | {x.asname or x.name.partition(".")[0]
                                                   for n in study.body
                                                   if isinstance(n, (ast.Import, ast.ImportFrom))
                                                   for x in n.names}
                        aliases[a.asname or a.name] = (_from_other_studies(study), bound)
    for tree in trees:
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.value.id in aliases and not node.attr.startswith("__"):
                imported, bound = aliases[node.value.id]
                if node.attr in imported or node.attr not in bound:
                    wrong.add(f"{node.value.id}.{node.attr}")
    assert not wrong, f"{path.name} reads {sorted(wrong)} through a study that does not define them"


def test_controllers_share_the_receding_horizon_base():
    from nmpc_teach.controllers import DoMPC, FullNMPC, LinearMPC, NMPC, RecedingHorizonController
    for cls in (NMPC, LinearMPC, FullNMPC, DoMPC):
        assert issubclass(cls, RecedingHorizonController)
        assert "step" not in vars(cls), f"{cls.__name__} writes its own step"
        assert cls.__module__.startswith("nmpc_teach.controllers."), cls.__module__


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_controllers_live_on_one_shelf(module, path):
    """No controller is defined outside nmpc_teach/controllers/ (studies only run them)."""
    if module.startswith("nmpc_teach.controllers"):
        return
    tree = ast.parse(path.read_text())
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            bases = {getattr(b, "id", getattr(b, "attr", None)) for b in node.bases}
            assert not bases & {"RecedingHorizonController", "CorrectionParameters"}, \
                f"{module} defines the controller {node.name}: it belongs in nmpc_teach/controllers/"


def test_coursework_imports_no_study_or_dashboard():
    """The autograder stands beside the CLI but needs only the check helper: grading a notebook
    must not load the experiments (they run in the graded kernel)."""
    for module, path in MODULES:
        if module.startswith("nmpc_teach.coursework"):
            layers = {_layer(t) for t, _, _ in _imports(module, path)} - {"package"}
            assert layers <= {"blocks", "coursework"}, f"{module} imports from {layers}"


def test_the_answer_key_is_no_module_of_the_package():
    """Solutions and hidden tests are instructor material: no module of the package holds them."""
    assert not (PKG / "coursework" / "key.py").exists()
    assert not [m for m, _ in MODULES if m.split(".")[-1] in ("key", "solutions", "answers")]
    assert (PKG.parent / "instructors" / "key.py").is_file()


def test_the_check_helper_loads_no_heavy_layer():
    """The notebooks' check helper imports numpy only, no study, dashboard or solver."""
    import subprocess
    import sys
    code = ("import sys; import nmpc_teach.exercises, nmpc_teach.check, nmpc_teach.variants; "
            "print(sorted(m for m in sys.modules if m.startswith(('nmpc_teach.studies', "
            "'nmpc_teach.dashboards', 'nmpc_teach.examples', 'nmpc_teach.coursework', 'otter'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out
    tree = ast.parse((PKG / "exercises.py").read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imported <= {"__future__", "numbers", "textwrap", "numpy"}, imported


def test_every_package_module_has_a_test_module():
    tests = {p.stem for p in (PKG.parent / "tests").glob("test_*.py")}
    missing = []
    for module, path in MODULES:
        parts = module.split(".")[1:]
        if not parts:
            continue
        if parts[0] == "dashboards":
            want = "test_dashboard_base" if len(parts) == 1 else f"test_dashboard_{parts[1]}"
        elif parts[0] in ("examples", "studies", "controllers", "coursework") and len(parts) == 2:
            want = f"test_{parts[0]}_{parts[1].lstrip('_')}"
        elif len(parts) == 1 and parts[0] in ("examples", "studies", "controllers", "coursework"):
            continue                                  # a package's __init__ only lists modules
        elif parts == ["__main__"]:
            want = "test_cli"
        else:
            want = f"test_{parts[0].lstrip('_')}"
        if want not in tests:
            missing.append((module, want))
    assert not missing, f"modules without their test module: {missing}"


def test_the_suite_tiers_are_registered_and_name_existing_tests():
    """The quick loop (``-m "not slow and not notebook and not site and not browser"``) rests
    on conftest.py's lists: every file and test they name exists, every marker is registered."""
    import ast
    import conftest
    root = Path(__file__).resolve().parents[1]
    text = (root / "pyproject.toml").read_text(encoding="utf-8")
    for marker in ("slow", "notebook", "site", "browser"):
        assert f'"{marker}: ' in text, marker
    assert "no:cacheprovider" not in text, "--lf and --ff need the cache provider"
    for name in set(conftest.TIERS) | conftest.SLOW_FILES | set(conftest.SLOW_TESTS):
        assert (root / "tests" / name).exists(), name
    for name, tests in conftest.SLOW_TESTS.items():
        tree = ast.parse((root / "tests" / name).read_text(encoding="utf-8"))
        defined = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        assert tests <= defined, (name, tests - defined)


def test_the_examples_load_neither_casadi_nor_scipy_integrate_until_used():
    """The README's first import (Example 2's model) stays light: CasADi and SciPy's
    integrators load only for the model that uses them."""
    import subprocess
    import sys
    code = ("import sys, nmpc_teach; from nmpc_teach.examples import ge_li_lee_model; "
            "print(sorted(m for m in ('casadi', 'scipy.integrate', 'do_mpc', 'control') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


MAX_FUNCTION_LINES = 90


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_functions_stay_short(module, path):
    """No function or method of the package over 90 lines (its docstring included): a reader
    holds one on a screen; a longer one holds two steps to split."""
    tree = ast.parse(path.read_text())
    long = [(n.name, n.lineno, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            and n.end_lineno - n.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"{module}: (name, line, length) over {MAX_FUNCTION_LINES} lines: {long}"
