"""The notebooks as stored in git: no outputs, the collection's template, navigation."""

import json
from pathlib import Path

import pytest

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NB_DIR.glob("[0-9][0-9]-*.ipynb"))


def _load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def _markdown(nb):
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")


def test_there_are_notebooks():
    assert NOTEBOOKS, f"no notebooks found in {NB_DIR}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_without_outputs(path):
    nb = _load(path)
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{path.name}: cell {i} has stored outputs"
            assert cell.get("execution_count") is None, f"{path.name}: cell {i} has an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_kernel_is_python3(path):
    assert _load(path)["metadata"].get("kernelspec", {}).get("name") == "python3"


@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if not p.name.startswith("00")], ids=lambda p: p.name)
def test_follows_the_template(path):
    text = _markdown(_load(path))
    first = "".join(_load(path)["cells"][0]["source"])
    assert "Paper: Section" in text, f"{path.name}: no 'Paper: Section ...' line"
    for heading in ("Learning goals", "What you should see", "Exercises", "References"):
        assert heading.lower() in text.lower(), f"{path.name}: no '{heading}' section"
    assert "00-start-here.ipynb" in text, f"{path.name}: no link to the start page"
    assert first.lstrip().startswith("#") or "00-start-here" in first


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_links_point_to_existing_notebooks(path):
    import re
    text = _markdown(_load(path))
    for target in re.findall(r"\]\(([^)#\s]+\.ipynb)", text):
        assert (NB_DIR / target).exists(), f"{path.name} links to missing {target}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_cell_has_a_unique_id(path):
    """nbformat warns of a cell without an ``id`` (MissingIDFieldWarning, "will become a hard
    error"); the exercises and the autograder find their cells by id."""
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    ids = [c.get("id") for c in cells]
    assert None not in ids, f"cells {[i for i, c in enumerate(ids) if c is None]} have no id"
    assert len(set(ids)) == len(ids), "two cells share an id"
