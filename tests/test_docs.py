"""The documentation site: built once per session in fast mode, then checked.

``built_site()`` runs the README's build command (``python -m sphinx -W -b html docs ...``)
with ``NMPC_TEACH_FAST=1`` into a temporary folder and records Sphinx's warnings in a file;
the browser test (``tests/test_browser.py``) opens the same build. Checked here: no warning;
a page per notebook that shows every figure the executed notebook has as a PNG image (the
dashboards' first figure too) and no widget or figure as its text repr; an API page per
public module listing each of its public names; no broken internal link or anchor.
"""

import atexit
import functools
import json
import os
import shutil
import subprocess
import sys
import tempfile
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import apipages  # noqa: E402  (docs/_ext: the API page generator)

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))


@functools.lru_cache(maxsize=None)
def _build():
    out = Path(tempfile.mkdtemp(prefix="nmpc-teach-site-"))
    atexit.register(shutil.rmtree, out, ignore_errors=True)
    warnings = out / "warnings.txt"
    env = {**os.environ, "NMPC_TEACH_FAST": "1"}
    env.pop("MPLBACKEND", None)
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
         "-w", str(warnings), "-d", str(out / "doctrees"), "docs", str(out / "html")],
        cwd=ROOT, env=env, capture_output=True, text=True)
    text = warnings.read_text() if warnings.exists() else ""
    failure = None if proc.returncode == 0 else \
        f"the site did not build (exit {proc.returncode}):\n{text}\n{proc.stderr[-4000:]}"
    return out / "html", text, out, failure


def built_site():
    """Build the site once per session (fast mode) and return ``(html folder, warnings
    text, build folder)``; a failed build (tried once) fails every test that asks for it."""
    html, text, out, failure = _build()
    if failure:
        pytest.fail(failure)
    return html, text, out


@pytest.fixture(scope="module")
def site():
    return built_site()[0]


class _Page(HTMLParser):
    """The ids, links and images of one HTML page."""

    def __init__(self):
        super().__init__()
        self.ids, self.links, self.images = set(), [], []
        self.text = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag in ("img", "script") and a.get("src"):
            self.links.append(a["src"])
        if tag == "link" and a.get("href"):
            self.links.append(a["href"])
        if tag == "img":
            self.images.append(a.get("src", ""))

    def handle_data(self, data):
        self.text.append(data)


@functools.lru_cache(maxsize=None)
def _parse(path):
    page = _Page()
    page.feed(Path(path).read_text(encoding="utf-8"))
    page.text = "".join(page.text)
    return page


def test_the_site_builds_without_warnings():
    _, warnings, _ = built_site()
    assert warnings.strip() == "", warnings


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_notebook_has_a_page_with_its_figures(site, nb):
    html = site / "notebooks" / f"{nb.stem}.html"
    assert html.exists(), f"no page for {nb.name}"
    page = _parse(html)
    executed = built_site()[2] / "jupyter_execute" / "notebooks" / nb.name
    outputs = [o for c in json.loads(executed.read_text())["cells"] if c["cell_type"] == "code"
               for o in c.get("outputs", [])]
    figures = sum("image/png" in o.get("data", {}) for o in outputs)
    assert figures >= 1, f"{nb.name} shows no figure"
    pngs = [src for src in page.images if src.endswith(".png") and "_images/" in src]
    assert len(pngs) >= figures, f"{nb.name}: {figures} figures executed, {len(pngs)} shown as PNG"
    for src in pngs:
        assert (html.parent / unquote(src)).stat().st_size > 1000, src
    # no dashboard shown as its widget repr, no figure as "<Figure size ...>"
    assert "VBox(children" not in page.text and "<Figure size" not in page.text
    # every dashboard the notebook builds shows its first figure
    dashboards = sum("application/vnd.jupyter.widget-view+json" in o.get("data", {}) and
                     "image/png" in o.get("data", {}) for o in outputs)
    widgets = sum("application/vnd.jupyter.widget-view+json" in o.get("data", {}) and
                  "VBox" in str(o["data"].get("text/plain", "")) for o in outputs)
    assert dashboards >= widgets


def test_notebook_pages_link_the_paper_by_section(site):
    linked = [nb.stem for nb in NOTEBOOKS
              if any(h.startswith("../paper.html#paper-section-")
                     for h in _parse(site / "notebooks" / f"{nb.stem}.html").links)]
    assert len(linked) == len(NOTEBOOKS), f"only {linked} link to the paper's sections"


@pytest.mark.parametrize("mod", apipages.public_modules())
def test_every_public_module_has_an_api_page_listing_its_names(site, mod):
    html = site / "api" / f"{mod}.html"
    assert html.exists(), f"no API page for {mod}"
    page = _parse(html)
    assert f"module-{mod}" in page.ids
    for name in apipages.public_names(mod):
        home = apipages.home(mod, name)
        if home is None:
            assert f"{mod}.{name}" in page.ids, f"{mod}.{name} is not documented on its page"
        else:
            kind, target = home
            anchor = f"module-{target}" if kind == "mod" else target
            assert any(h.endswith(f"#{anchor}") for h in page.links), \
                f"{mod}.{name} does not link to {target}"


def test_the_api_reference_documents_the_main_blocks(site):
    ids = set().union(*(_parse(p).ids for p in (site / "api").glob("*.html")))
    for name in ("controller.NMPC", "predictor.predict", "simulation.simulate",
                 "observer.NewtonObserver", "correction.PastInformationCorrection",
                 "settings.MPCSettings", "models.StrictFeedbackModel", "full_nmpc", "linear_mpc"):
        assert f"nmpc_teach.{name}" in ids or f"module-nmpc_teach.{name}" in ids, name


def test_no_broken_internal_link(site):
    broken = []
    for html in site.rglob("*.html"):
        if html.relative_to(site).parts[0] == "_static":   # the theme's template macros
            continue
        for link in _parse(html).links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("mailto:", "javascript:")):
                continue
            target = (html.parent / unquote(parts.path)).resolve() if parts.path else html
            if not target.exists():
                broken.append(f"{html.relative_to(site)}: {link}")
            elif parts.fragment and target.suffix == ".html" \
                    and unquote(parts.fragment) not in _parse(target).ids:
                broken.append(f"{html.relative_to(site)}: {link} (no such anchor)")
    assert not broken, "\n".join(sorted(set(broken))[:40])


def test_the_landing_page_has_the_overview_the_map_and_the_findings(site):
    page = _parse(site / "index.html")
    for text in ("Output-Feedback Model Predictive Control", "Measured findings",
                 "Where the printed paper reproduces"):
        assert text in page.text, text
    for nb in NOTEBOOKS:
        assert f"notebooks/{nb.stem}.html" in page.links, nb.stem
    assert "paper.html" in page.links and "setup.html" in page.links
