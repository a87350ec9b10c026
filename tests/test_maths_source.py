"""The notebooks' maths parses the same in MyST (the site) as in JupyterLab (issue 34).

JupyterLab pairs ``$`` and ``$$`` leniently; MyST's ``dollarmath`` does not: a ``$$…$$`` block
inside a paragraph (no blank line around it) made it pair the dollars across the prose of
notebook 09's Theory, typesetting sentences as maths and leaving TeX raw. These tests parse
every markdown cell with the site's own MyST parser (the extensions of ``docs/conf.py``) and
check that every display block is a paragraph of its own, that no maths span holds prose and
that no ``$`` is left in the text. (A check of the rendered pages in a browser is the site's.)
"""

import re
from pathlib import Path

import nbformat
import pytest

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NB_DIR.glob("[0-9][0-9]-*.ipynb"))
# words of English prose that no formula of the collection contains (outside \text{...})
PROSE = re.compile(r"(?<!\\)\b(the|and|is|it|of|with|to|at|when)\b")
TEXT = re.compile(r"\\(text|mathrm|operatorname)\{[^}]*\}")


def _parser():
    from markdown_it.renderer import RendererHTML
    from myst_parser.config.main import MdParserConfig
    from myst_parser.parsers.mdit import create_md_parser
    return create_md_parser(MdParserConfig(enable_extensions={"dollarmath", "amsmath", "colon_fence"}),
                            RendererHTML)


def _markdown_cells(path):
    return [(c.get("id"), c.source) for c in nbformat.read(path, as_version=4).cells
            if c.cell_type == "markdown"]


def problems(source, md):
    """What MyST makes of the maths of one markdown source that JupyterLab would not."""
    found = []
    for para in re.split(r"\n[ \t]*\n", source):
        if "$$" in para:
            text = para.strip()
            if not (text.startswith("$$") and text.endswith("$$") and text.count("$$") == 2):
                found.append(f"a $$ block shares its paragraph: {text[:60]!r}")

    def walk(tokens):
        for t in tokens:
            if t.type.startswith("math"):
                body = TEXT.sub("", t.content)
                if PROSE.search(body) or "$" in t.content:
                    found.append(f"prose in a {t.type}: {t.content[:60]!r}")
            elif t.type == "text" and "$" in t.content:
                found.append(f"a raw $ in the text: {t.content[:60]!r}")
            walk(t.children or [])
    walk(md.parse(source))
    return found


def test_the_check_sees_what_issue_34_found():
    md = _parser()
    bad = ("the cost,\n$$V = \\sum_i e_i^2,$$\nwith $u_d = 1$ and $x_d = 2$: it *regulates*.")
    assert any("shares its paragraph" in p for p in problems(bad, md))
    assert any("prose in a math" in p for p in problems(bad, md))
    good = "the cost,\n\n$$V = \\sum_i e_i^2,$$\n\nwith $u_d = 1$ and $x_d = 2$: it *regulates*."
    assert problems(good, md) == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_maths_parses_the_same_on_the_site(path):
    md = _parser()
    found = [f"{cid}: {p}" for cid, source in _markdown_cells(path) for p in problems(source, md)]
    assert not found, f"{path.name}: " + "; ".join(found)
