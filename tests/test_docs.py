"""The documentation site: built once per session in fast mode, then checked.

``built_site()`` runs the README's build command (``python -m sphinx -W -b html docs ...``)
with ``NMPC_TEACH_FAST=1`` into a temporary folder and records Sphinx's warnings in a file;
the browser test (``tests/test_browser.py``) opens the same build. The notebooks are not
executed a second time for it: their outputs are those of the suite's one run of each
notebook (``tests/test_notebook_outputs.py``: the stored cells as stored, in the build's
environment), handed to myst-nb through its cache (``-D nb_execution_mode=cache``); a
notebook whose run raised is left out of the cache, so that myst-nb executes it and the
build fails on its error as the README's build does. Checked here: no warning;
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
# one worker (pytest-xdist) builds the site once and runs every check of it, and the browser's
pytestmark = pytest.mark.xdist_group("site")


def _runs():
    """Every notebook's one run of the session (``tests/test_notebook_outputs.py``): those no
    other worker is making first (made here, from the last notebook down: the notebooks'
    tests ask from the first one up), then the rest (waiting for them)."""
    from test_notebook_outputs import run_notebook
    runs = {nb: run_notebook(nb, wait=False) for nb in reversed(NOTEBOOKS)}
    return {nb: runs[nb] or run_notebook(nb) for nb in NOTEBOOKS}


def _cache(folder):
    """A jupyter-cache in ``folder`` holding every notebook's stored cells with the outputs
    of its run (myst-nb matches a notebook by its code); returns the notebooks left out."""
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn
    from test_notebook_outputs import site_copy
    cache, missing = get_cache(str(folder)), []
    for nb, run in _runs().items():
        copy = site_copy(nb, run)
        if copy is None:
            missing.append(nb.name)
        else:
            cache.cache_notebook_bundle(CacheBundleIn(copy, str(ROOT / "docs" / "notebooks" / nb.name)),
                                        check_validity=False, overwrite=True)
    return missing


@functools.lru_cache(maxsize=None)
def _build():
    out = Path(tempfile.mkdtemp(prefix="nmpc-teach-site-"))
    atexit.register(shutil.rmtree, out, ignore_errors=True)
    warnings = out / "warnings.txt"
    _cache(out / "jupyter_cache")
    env = {**os.environ, "NMPC_TEACH_FAST": "1"}
    env.pop("MPLBACKEND", None)
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
         "-w", str(warnings), "-d", str(out / "doctrees"),
         "-D", "nb_execution_mode=cache", "-D", f"nb_execution_cache_path={out / 'jupyter_cache'}",
         "docs", str(out / "html")],
        cwd=ROOT, env=env, capture_output=True, text=True)
    text = warnings.read_text() if warnings.exists() else ""
    (out / "build.log").write_text(proc.stdout + proc.stderr)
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


def test_myst_nb_finds_the_run_of_each_notebook_in_the_cache(tmp_path):
    """What ``_cache`` stores is what myst-nb's cache mode looks up for the stored notebook
    (matched by its code cells), and the outputs merged in are the run's."""
    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn
    from test_notebook_outputs import _fake_run, site_copy
    path = NOTEBOOKS[0]
    cache = get_cache(str(tmp_path))
    cache.cache_notebook_bundle(CacheBundleIn(site_copy(path, _fake_run(path)), str(path)),
                                check_validity=False, overwrite=True)
    stored = nbformat.read(path, as_version=4)
    _, merged = cache.merge_match_into_notebook(stored)
    code = [i for i, c in enumerate(stored.cells) if c.cell_type == "code"]
    assert [merged.cells[i].outputs[0]["text"] for i in code] == [f"cell {i}\n" for i in code]
    stored.cells[code[0]].source += "\n"                  # a changed notebook is not matched
    with pytest.raises(KeyError):
        cache.match_cache_notebook(stored)


def _executed(nb):
    """The executed notebook the site shows for ``nb``: the suite's run of its stored cells
    (what the build's cache held; myst-nb's copy in jupyter_execute/ keeps no outputs then)."""
    from test_notebook_outputs import run_notebook, site_copy
    copy = site_copy(nb, run_notebook(nb))
    assert copy is not None, f"{nb.name}: its run raised (tests/test_notebook_outputs.py says where)"
    return copy


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_page_shows_what_the_suites_run_of_the_notebook_printed(site, nb):
    """Every line the suite's run of the notebook printed is on its page (timings too: a
    build that executed the notebook again would show other numbers)."""
    text = _parse(site / "notebooks" / f"{nb.stem}.html").text
    lines = [line.strip() for c in _executed(nb).cells if c.cell_type == "code" for o in c.get("outputs", [])
             if o.output_type == "stream" and o.name == "stdout" for line in o.text.splitlines()]
    missing = [line for line in lines if line and line not in text]
    assert lines and not missing, f"{len(missing)} printed lines not on the page: {missing[:5]}"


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
    outputs = [o for c in _executed(nb).cells if c["cell_type"] == "code" for o in c.get("outputs", [])]
    figures = sum("image/png" in o.get("data", {}) for o in outputs)
    assert figures >= 1, f"{nb.name} shows no figure"
    pngs = [src for src in page.images if src.endswith(".png") and "_images/" in src]
    inline = [src for src in page.images if src.startswith("data:image/png;base64,")]
    assert len(pngs) + len(inline) >= figures, \
        f"{nb.name}: {figures} figures executed, {len(pngs) + len(inline)} shown as PNG"
    for src in pngs:
        assert (html.parent / unquote(src)).stat().st_size > 1000, src
    for src in inline:      # a static dashboard: its figure inline, beside its numbers
        assert len(src) > 1000, src[:80]
    # no dashboard shown as its widget repr, no figure as "<Figure size ...>"
    assert "VBox(children" not in page.text and "<Figure size" not in page.text
    # every dashboard the notebook builds shows its first figure
    dashboards = sum("application/vnd.jupyter.widget-view+json" in o.get("data", {}) and
                     "image/png" in o.get("data", {}) for o in outputs)
    # each shows its numbers line and the slider values it was drawn with
    assert page.text.count("Drawn with:") >= dashboards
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
    for name in ("controllers.nmpc.NMPC", "predictor.predict", "simulation.simulate",
                 "observer.NewtonObserver", "correction.PastInformationCorrection",
                 "settings.MPCSettings", "models.StrictFeedbackModel", "controllers.full_nmpc",
                 "controllers.linear_mpc", "qp.objective"):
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
    assert "Output-Feedback Model Predictive Control" in page.text
    for nb in NOTEBOOKS:
        assert f"notebooks/{nb.stem}.html" in page.links, nb.stem
    for target in ("paper.html", "setup.html", "findings.html", "speed.html", "notation.html",
                   "bibliography.html", "design.html"):
        assert target in page.links, target
    findings = _parse(site / "findings.html").text
    for text in ("Measured findings", "Where the printed paper reproduces", "Where it does not"):
        assert text in findings, text


# -- offline, downloadable, no residue (issue 19) -------------------------------------------

def _pages(site):
    return [p for p in site.rglob("*.html") if p.relative_to(site).parts[0] not in ("_static", "_modules")]


def test_no_page_loads_or_links_anything_from_another_host(site):
    """Every script, style sheet, image, frame and link is on the site itself (or a data:
    URI): the site works offline and tells no other host that it was opened."""
    foreign = []
    for html in site.rglob("*.html"):
        if html.relative_to(site).parts[0] == "_static":
            continue
        for link in _parse(html).links:
            parts = urlsplit(link)
            if parts.scheme in ("", "data", "mailto", "javascript") and not parts.netloc:
                continue
            foreign.append(f"{html.relative_to(site)}: {link}")
    for css in site.rglob("*.css"):
        for url in __import__("re").findall(r"url\(\s*['\"]?(https?:)?//([^'\")]+)", css.read_text(errors="ignore")):
            foreign.append(f"{css.relative_to(site)}: //{url[1]}")
    assert not foreign, "\n".join(sorted(set(foreign))[:40])


def test_the_maths_is_served_from_the_site(site):
    page = _parse(site / "notebooks" / "01-predictor.html")
    mathjax = [h for h in page.links if "mathjax" in h.lower()]
    assert mathjax and all(not urlsplit(h).netloc for h in mathjax), mathjax
    assert (site / "_static" / "mathjax" / "tex-chtml.js").stat().st_size > 100_000


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_notebook_page_offers_its_executed_ipynb_as_a_file_download(site, nb):
    """A visible link under the title saves (``download``) the notebook the page shows: the
    stored cells with the outputs of the site's run (the theme's menu links the same file)."""
    import re
    html = site / "notebooks" / f"{nb.stem}.html"
    downloads = [h for h in _parse(html).links if h.endswith(f"{nb.stem}.ipynb")]
    assert downloads, f"{nb.stem}: no link to the .ipynb"
    text = html.read_text(encoding="utf-8")
    visible = [tag for tag in re.findall(r"<a [^>]*>", text)
               if f'download="{nb.stem}.ipynb"' in tag and re.search(rf'href="[^"]*{nb.stem}\.ipynb"', tag)]
    assert visible, f"{nb.stem}: no link with the download attribute"
    stored = nbformat_read(nb)
    shown = _executed(nb)
    for href in set(downloads):
        target = (html.parent / unquote(href)).resolve()
        assert target.exists(), href
        got = json.loads(target.read_text(encoding="utf-8"))
        assert ["".join(c["source"]) for c in got["cells"]] == [c.source for c in stored.cells]
        outputs = [c.get("outputs", []) for c in got["cells"] if c["cell_type"] == "code"]
        want = [c.outputs for c in shown.cells if c.cell_type == "code"]
        assert any(outputs) and len(outputs) == len(want), f"{href}: no outputs"
        def printed(outs):                    # stored JSON keeps a text as a list of lines
            return ["".join(o.get("text", "")) for o in outs if o.get("output_type") == "stream"]
        assert [printed(o) for o in outputs] == [printed(o) for o in want], f"{href}: other outputs than the page's"


def nbformat_read(path):
    import nbformat
    return nbformat.read(path, as_version=4)


PROGRESS_BAR = __import__("re").compile(r"\d+%\|[^|\n]*\|\s*\d+/\d+|\d+/\d+ \[\d+:\d+<")


def test_no_static_output_shows_a_progress_bar(site):
    bars = [f"{p.stem}: {m.group(0)}" for p in (site / "notebooks").glob("*.html")
            for m in PROGRESS_BAR.finditer(_parse(p).text)]
    assert not bars, "\n".join(bars[:20])


def test_the_repository_is_linked_from_every_page(site):
    for html in (site / "index.html", site / "notebooks" / "01-predictor.html", site / "api" / "nmpc_teach.html"):
        assert any(h.endswith("repository.html") for h in _parse(html).links), html.name
    assert "nmpc-teach" in _parse(site / "repository.html").text


# -- the reader's reference and the findings ----------------------------------------------

def test_the_notation_page_names_every_symbol(site):
    text = _parse(site / "notation.html").text
    for symbol in (r"H_p", r"H_u", r"\Psi", r"\Omega", r"\Upsilon", r"\Delta U", r"H_h", "Q", "R",
                   r"\Delta f_i", r"\rho", r"Y_N", r"t_s"):
        assert symbol in text, symbol
    assert "eq. (5)" in text and "eq. (7)" in text and "eq. (12)" in text


def test_the_notebooks_reference_lists_link_the_bibliography(site):
    ids = _parse(site / "bibliography.html").ids
    for anchor in ("bib-paper", "bib-maciejowski2002", "bib-moraal1995", "bib-ge2003"):
        assert anchor in ids, anchor
    linked = set()
    for nb in NOTEBOOKS:
        for h in _parse(site / "notebooks" / f"{nb.stem}.html").links:
            if h.startswith("../bibliography.html#"):
                assert h.split("#")[1] in ids, h
                linked.add(h.split("#")[1])
    assert {"bib-paper", "bib-maciejowski2002", "bib-moraal1995", "bib-ge2003"} <= linked, linked
    assert "IEEE Transactions on Automatic Control" in _parse(site / "bibliography.html").text


def test_the_gallery_has_a_card_with_a_figure_per_notebook(site):
    html = (site / "index.html").read_text(encoding="utf-8")
    for nb in NOTEBOOKS:
        assert f'href="notebooks/{nb.stem}.html"' in html, nb.stem
    cards = __import__("re").findall(r'<img[^>]+class="[^"]*sd-card-img-top[^"]*"[^>]*src="([^"]+)"', html) or \
        __import__("re").findall(r'<img[^>]+src="([^"]+)"[^>]+class="[^"]*sd-card-img-top', html)
    assert len(cards) == len(NOTEBOOKS), cards
    for src in cards:
        assert (site / unquote(src)).stat().st_size > 5000, src


def test_the_findings_page_lists_every_reading_s_threshold():
    """Every claim reading of the figures command's thresholds (Fig. 5b's "input
    unaffected" among them) has its row on the findings page, with its numbers."""
    site, _, _ = built_site()
    import findings
    data = json.loads((ROOT / "docs" / "_generated" / "figures.json").read_text())
    rows = findings.threshold_rows(data)
    names = [r[0] for r in rows]
    assert "Fig. 5b, input unaffected" in names and "Fig. 5a" in names and len(rows) >= 5, names
    html = (site / "findings.html").read_text(encoding="utf-8")
    import re
    table = re.search(r'<table[^>]*claim-thresholds.*?</table>', html, re.S)
    assert table, "no thresholds table on the findings page"
    cells = [re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", table.group(0), re.S)]
    import html as html_lib
    cells = [html_lib.unescape(c) for c in cells]
    for row in rows:
        at = cells.index(row[0])
        assert cells[at:at + 4] == list(row[:4]), (row, cells[at:at + 4])


def test_the_build_log_has_no_kernel_transport_or_nbformat_warning():
    """The build's log (stdout and stderr): no ipykernel "running over TCP" line (the build's
    kernels use IPC: docs/_ext/kernels.py; tests/test_site_switch.py starts one) and no
    nbformat warning (a cell without an id, an invalid notebook)."""
    _, _, out = built_site()
    log = (out / "build.log").read_text()
    assert "running over TCP" not in log, log[-2000:]
    import re
    nbformat_warning = re.search(r"nbformat\S*\s.*Warning|\w+Warning: .*(cell|notebook)|Notebook JSON is invalid",
                                 log, re.I)
    assert not nbformat_warning, nbformat_warning.group(0)


def test_the_gallery_shows_each_notebook_s_own_figure_with_a_specific_alt_text(site):
    """One card per notebook; every card's image is another picture, and its alt text says
    what the figure shows (the notebook's metadata), not a generic "the figure of ..."."""
    import hashlib
    import re
    html = (site / "index.html").read_text(encoding="utf-8")
    imgs = [dict(re.findall(r'(\w+)="([^"]*)"', tag)) for tag in re.findall(r"<img [^>]*>", html)
            if "sd-card-img-top" in tag]
    assert len(imgs) == len(NOTEBOOKS), imgs
    digests = [hashlib.sha256((site / unquote(i["src"])).read_bytes()).hexdigest() for i in imgs]
    assert len(set(digests)) == len(digests), "two cards show the same image"
    alts = [i.get("alt", "") for i in imgs]
    assert len(set(alts)) == len(alts), alts
    for alt in alts:
        assert len(alt.split()) >= 10 and "first figure" not in alt and "main figure" not in alt, alt
    for nb in NOTEBOOKS:
        card = json.loads(nb.read_text(encoding="utf-8"))["metadata"]["nmpc_teach"]["card"]
        assert " ".join(card["alt"].split()) in [__import__("html").unescape(a) for a in alts], nb.stem


def test_the_findings_numbers_come_from_the_build():
    """The findings page's numbers are the figures command's JSON of this build, formatted
    (no number typed by hand: the page's source has none of them)."""
    site, _, _ = built_site()
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    import findings
    data = findings.with_build(json.loads((ROOT / "docs" / "_generated" / "figures.json").read_text()))
    source = (ROOT / "docs" / "findings.md").read_text(encoding="utf-8")
    import re
    specs = re.findall(r"\{finding\}`([^`]+)`", source)
    assert len(specs) >= 20
    text = _parse(site / "findings.html").text
    for spec in specs:
        shown = findings.lookup(data, spec)
        assert shown in text, (spec, shown)
    # outside the roles, the page's prose types no measured number (settings such as
    # Hp = 3 or the bounds are the paper's, not findings)
    prose = re.sub(r"\{finding\}`[^`]+`", "", source)
    prose = re.sub(r"\$[^$]*\$", "", prose)
    typed = re.findall(r"(?<![\w.(\[])\d+\.\d{2,}", prose)
    definitions = {"0.01"}      # "steps violating the bounds by more than 0.01": the metric's definition
    assert not set(typed) - definitions, typed
    assert "{finding}" not in text and "benchmark-report" not in _parse(site / "speed.html").text
    assert re.search(r"\d+(\.\d+)? (µs|ms|s)\b", _parse(site / "speed.html").text)


# -- the API pages ---------------------------------------------------------------------------

def test_api_pages_have_no_empty_entry_no_duplicate_and_source_links(site):
    import re
    seen, empty = {}, []
    for html in (site / "api").glob("nmpc_teach*.html"):
        text = html.read_text(encoding="utf-8")
        for m in re.finditer(r'<dt class="sig sig-object py" id="([^"]+)">(.*?)</dt>\s*<dd>(.*?)</dd>', text, re.S):
            name, body = m.group(1), re.sub(r"<[^>]+>", "", m.group(3)).strip()
            if name in seen:
                empty.append(f"{name}: documented on {seen[name]} and {html.name}")
            seen[name] = html.name
            if not body:
                empty.append(f"{name} ({html.name}): an empty entry")
    assert len(seen) > 100
    assert not empty, "\n".join(empty[:30])
    page = _parse(site / "api" / "nmpc_teach.simulation.html")
    assert any("_modules/nmpc_teach/simulation" in h for h in page.links), "no source link"


# -- what a reader sees in the notebooks' outputs ----------------------------------------------

RAW_TEX = __import__("re").compile(r"_\{|\b[a-zA-Z]_d\b|\\[a-zA-Z]+|\$|[A-Za-z]_[A-Za-z]")


def _outputs(site):
    """(notebook, kind, text) of every table header and widget label/caption shown."""
    import re
    for html in sorted((site / "notebooks").glob("*.html")):
        text = html.read_text(encoding="utf-8")
        for block in re.findall(r'<div class="cell_output docutils container">(.*?)</div>\s*</div>\s*</div>',
                                text, re.S):
            for th in re.findall(r"<th[^>]*>(.*?)</th>", block, re.S):
                yield html.stem, "table header", re.sub(r"<[^>]+>", "", th)
            for cap in re.findall(r'class="nmpc-dashboard-caption">(.*?)</p>', block, re.S):
                yield html.stem, "widget labels", re.sub(r"<[^>]+>", "", cap)
            # code shown as code (08 displays do-mpc's source) is not printed output
            block = re.sub(r'<div class="highlight.*?(</pre>\s*</div>|$)', "", block, flags=re.S)
            yield html.stem, "output", re.sub(r"<[^>]+>", " ", block)


def test_no_table_header_or_widget_label_shows_raw_tex(site):
    bad = [f"{nb}: {kind} {t!r}" for nb, kind, t in _outputs(site)
           if kind != "output" and RAW_TEX.search(t)]
    assert not bad, "\n".join(bad[:30])


def test_no_output_prints_none_a_raw_complex_array_or_minus_zero(site):
    import re
    bad = []
    for nb, kind, text in _outputs(site):
        if kind != "output":
            continue
        for pattern, what in ((r"\bNone\b", "None"), (r"[+-]\d*\.?\d*j\b|\+0\.j", "a raw complex number"),
                              (r"(?<![\w.])-0\.(?!\d)", "-0.")):
            for m in re.finditer(pattern, text):
                bad.append(f"{nb}: {what}: …{text[max(0, m.start() - 40):m.end() + 20]!r}…")
    assert not bad, "\n".join(bad[:30])


def test_no_shown_table_has_a_bare_positional_index(site):
    import re
    bare = []
    for html in sorted((site / "notebooks").glob("*.html")):
        for table in re.findall(r"<table[^>]*>(.*?)</table>", html.read_text(encoding="utf-8"), re.S):
            rows = [re.sub(r"<[^>]+>", "", h).strip()
                    for h in re.findall(r'<th[^>]*class="[^"]*row_heading[^"]*"[^>]*>(.*?)</th>', table, re.S)]
            if len(rows) >= 2 and rows == [str(i) for i in range(len(rows))]:
                bare.append(f"{html.stem}: rows {rows}")
    assert not bare, "\n".join(bare)


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_pages_link_their_names_to_the_api(site, nb):
    """Names in the code cells (sphinx-codeautolink) and in the text (docs/_ext/apilinks.py)
    link to their API entries, and every such link resolves (test_no_broken_internal_link)."""
    html = (site / "notebooks" / f"{nb.stem}.html").read_text(encoding="utf-8")
    assert "sphinx-codeautolink-a" in html, "no name in the code cells links to the API"
    text_links = [h for h in _parse(site / "notebooks" / f"{nb.stem}.html").links
                  if h.startswith("../api/")]
    assert text_links, "no link to the API"
