"""A real-browser test: JupyterLab in headless Chromium, Run All, move a slider.

Skipped cleanly when Debian's ``chromium`` or the ``playwright`` package is missing;
``.ci/run`` installs chromium so that CI does run it. The server runs on a temporary copy
of the notebooks (JupyterLab autosaves), on 127.0.0.1 with a known token; screenshots
go to pytest's temporary folder.
"""

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
TOKEN = "nmpc-teach-browser-test"
# pytest-xdist: the JupyterLab tests share one worker (one server, one browser); the site tests
# run in the worker that builds the site (tests/test_docs.py) and open that one build
LAB, SITE = pytest.mark.xdist_group("lab"), pytest.mark.xdist_group("site")

playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
if not Path(CHROMIUM).exists():  # pragma: no cover - depends on the machine
    pytest.skip("Debian's chromium is not installed", allow_module_level=True)

FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab")
    shutil.copytree(NB_DIR, root / "notebooks")
    port = _free_port()
    env = {**os.environ, "NMPC_TEACH_FAST": "1"}
    env.pop("MPLBACKEND", None)
    log = open(root / "lab.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
         f"--port={port}", f"--IdentityProvider.token={TOKEN}", f"--ServerApp.root_dir={root / 'notebooks'}",
         "--ServerApp.open_browser=False", "--LabApp.news_url=", "--LabApp.check_for_updates_class="
         "jupyterlab.NeverCheckForUpdate"],
        stdout=log, stderr=subprocess.STDOUT, env=env, cwd=root)
    url = f"http://127.0.0.1:{port}"
    deadline = time.time() + 90
    while time.time() < deadline:
        try:
            urllib.request.urlopen(f"{url}/api/status?token={TOKEN}", timeout=2)
            break
        except OSError:
            time.sleep(0.5)
    else:
        proc.terminate()
        pytest.fail("JupyterLab did not start: " + (root / "lab.log").read_text()[-2000:])
    yield url
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
    log.close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"  # the notebook tab in front

# JupyterLab (>= 4.2) renders cells with `content-visibility: auto`: after "Run All" the view
# scrolls to the last cell and a dashboard further up is in the DOM but not rendered, so a
# student (and this test) scrolls back to it before touching the slider.
_IDLE = f"""() => {{
    const t = document.querySelector('.jp-StatusBar-Widget, #jp-main-statusbar');
    const busy = Array.from(document.querySelectorAll('{PANEL} .jp-InputPrompt'))
        .some(p => p.innerText.includes('*'));
    return t && /Python 3/.test(t.innerText) && t.innerText.includes('Idle') && !busy; }}"""


def _open_and_run_all(browser, lab, name):
    """A new page with the notebook ``name`` open in its own workspace, after "Run All" was
    clicked (the caller waits for what it needs)."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.set_default_timeout(120_000)
    # a workspace of its own, so that no tab restored from an earlier test stands in front
    page.goto(f"{lab}/lab/workspaces/{Path(name).stem}/tree/{name}?token={TOKEN}&reset")
    page.wait_for_function(_IDLE, timeout=120_000)  # a kernel exists and is idle
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click(timeout=30_000)
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click(timeout=30_000)
    return page


def _run_all_and_move_slider(browser, lab, name, shots):
    page = _open_and_run_all(browser, lab, name)
    # the dashboard exists, then every cell has run
    page.locator(f"{PANEL} .jupyter-widgets .noUi-handle").first.wait_for(state="attached", timeout=240_000)
    page.wait_for_function(_IDLE, timeout=240_000)
    # mark the first slider that can still move right, and the image and text of its dashboard
    found = page.evaluate(f"""() => {{
        for (const h of document.querySelectorAll('{PANEL} .jupyter-widgets .noUi-handle')) {{
            if (Number(h.getAttribute('aria-valuenow')) >= Number(h.getAttribute('aria-valuemax'))) continue;
            let box = h.closest('.widget-vbox');
            while (box && !box.querySelector('img')) box = box.parentElement.closest('.widget-vbox');
            if (!box) continue;
            h.setAttribute('data-test', 'slider');
            box.querySelector('img').setAttribute('data-test', 'figure');
            const html = box.querySelector('.widget-html-content');
            if (html) html.setAttribute('data-test', 'numbers');
            h.scrollIntoView({{block: 'center'}});
            return true;
        }}
        return false; }}""")
    assert found, "no dashboard slider that can move right"
    handle, img = page.locator("[data-test=slider]"), page.locator("img[data-test=figure]")
    html = page.locator("[data-test=numbers]")
    handle.wait_for(state="visible", timeout=30_000)
    img.wait_for(state="visible", timeout=30_000)
    page.screenshot(path=str(shots / f"{name}-before.png"), full_page=False)
    before_src = img.get_attribute("src")
    before_text = html.inner_text() if html.count() else ""
    handle.focus()
    handle.press("ArrowRight")
    page.wait_for_function(
        "(old) => { const i = document.querySelector('img[data-test=figure]'); return i && i.src !== old; }",
        arg=before_src, timeout=60_000)
    # the callback sets the image before the text: wait for the text too (a while), then read it
    try:
        page.wait_for_function(
            "(old) => { const h = document.querySelector('[data-test=numbers]');"
            " return !h || h.innerText !== old; }", arg=before_text, timeout=15_000)
    except playwright_api.TimeoutError:
        pass  # unchanged: the assertion below reports it
    after_text = html.inner_text() if html.count() else ""
    page.screenshot(path=str(shots / f"{name}-after.png"), full_page=False)
    errors = page.locator(f"{PANEL} .jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']")
    err_text = "\n".join(errors.all_inner_texts())
    page.close()
    return before_text, after_text, err_text


@LAB
@pytest.mark.parametrize("name", ["00-start-here.ipynb", "06-example2-model-correction.ipynb"])
def test_slider_redraws_the_figure_in_jupyterlab(browser, lab, name, tmp_path):
    if not (NB_DIR / name).exists():
        pytest.skip(f"{name} does not exist yet")
    before, after, errors = _run_all_and_move_slider(browser, lab, name, tmp_path)
    assert "Traceback" not in errors and "Error" not in errors, errors
    assert before != after, "the printed numbers did not change when the slider moved"


@LAB
def test_notebook_05_shows_fig2_as_an_image(browser, lab, tmp_path):
    """After Run All, the cell that shows Fig. 2 has a PNG image that the browser decoded
    (not the text ``<Figure size ...>``)."""
    name = "05-example1-flexible-joint-robot.ipynb"
    page = _open_and_run_all(browser, lab, name)
    page.locator(f"{PANEL} .jupyter-widgets .noUi-handle").first.wait_for(state="attached", timeout=240_000)
    page.wait_for_function(_IDLE, timeout=240_000)
    found = page.evaluate(f"""() => {{
        for (const cell of document.querySelectorAll('{PANEL} .jp-CodeCell')) {{
            const src = cell.querySelector('.jp-InputArea');
            if (!src || !src.textContent.includes('show(fig2_figure(run, full))')) continue;
            cell.setAttribute('data-test', 'fig2-cell');
            cell.scrollIntoView({{block: 'start'}});
            return true;
        }}
        return false; }}""")
    assert found, "no cell shows fig2_figure(run, full)"
    img = page.locator("[data-test=fig2-cell] .jp-OutputArea-output img").first
    img.wait_for(state="visible", timeout=30_000)
    page.wait_for_function(
        "() => { const i = document.querySelector('[data-test=fig2-cell] .jp-OutputArea-output img');"
        " return i && i.complete && i.naturalWidth > 0; }", timeout=30_000)
    src = img.get_attribute("src") or ""
    width = img.evaluate("i => i.naturalWidth")
    text = page.locator("[data-test=fig2-cell] .jp-OutputArea").first.inner_text()
    page.screenshot(path=str(tmp_path / f"{name}-fig2.png"), full_page=False)
    page.close()
    assert src.startswith("data:image/png") or src.startswith("blob:"), src[:80]
    assert width > 0
    assert "<Figure size" not in text


# -- the documentation site (built once by tests/test_docs.py, fast mode) -------------------

def _site_page(browser, url, shots, name):
    """Open a page of the built site with every request off this machine refused."""
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file:")
               else route.abort())
    page.goto(url)
    page.wait_for_load_state("load")
    page.screenshot(path=str(shots / f"{name}.png"), full_page=False)
    return page


def _shown_figures(page):
    """The notebook outputs' PNG images that the browser decoded and lays out."""
    return page.evaluate("""() => Array.from(document.querySelectorAll('.cell_output img'))
        .filter(i => (i.src.endsWith('.png') || i.src.startsWith('data:image/png')) && i.complete
                     && i.naturalWidth > 100
                     && i.getBoundingClientRect().width > 100)
        .map(i => i.getAttribute('src'))""")


@SITE
def test_the_built_site_shows_the_notebooks_figures(browser, tmp_path):
    from test_docs import built_site   # the one build of the session
    site = built_site()[0]
    page = _site_page(browser, (site / "index.html").as_uri(), tmp_path, "site-index")
    assert "nmpc-teach" in page.title()
    page.locator("article .sd-card", has_text="01 · The predictor").first.click()   # its gallery card
    page.wait_for_load_state("load")
    page.locator(".cell_output img").last.scroll_into_view_if_needed()
    page.screenshot(path=str(tmp_path / "site-01.png"), full_page=False)
    assert page.url.endswith("notebooks/01-predictor.html")
    assert _shown_figures(page), "the notebook page shows no figure"
    page.close()
    page = _site_page(browser, (site / "notebooks" / "05-example1-flexible-joint-robot.html").as_uri(),
                      tmp_path, "site-05")
    assert len(_shown_figures(page)) >= 2
    page.close()


@SITE
def test_the_built_site_renders_its_maths_offline(browser, tmp_path):
    """Every page of the site, opened with every request off this machine refused: no
    request is refused (nothing is loaded from another host), MathJax (served from the site)
    typesets the formulas, and no raw ``\\(`` is left in the text."""
    from test_docs import built_site
    site = built_site()[0]
    pages = ["index.html", "findings.html", "notation.html", "design.html", "paper.html",
             *[f"notebooks/{p.name}" for p in sorted((site / "notebooks").glob("*.html"))]]
    problems = []
    for name in pages:
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        refused = []

        def route(r, refused=refused):
            if r.request.url.startswith(("file:", "data:")):
                r.continue_()
            else:
                refused.append(r.request.url)
                r.abort()

        page.route("**/*", route)
        page.goto((site / name).as_uri())
        page.wait_for_load_state("load")
        page.wait_for_function("() => !window.MathJax || (MathJax.startup && MathJax.startup.promise)",
                               timeout=30_000)
        page.evaluate("() => window.MathJax ? MathJax.startup.promise : null")
        text = page.evaluate("() => document.querySelector('article').innerText")
        typeset = page.evaluate("() => document.querySelectorAll('mjx-container').length")
        has_maths = page.evaluate("() => document.querySelectorAll('article .math').length")
        if refused:
            problems.append(f"{name}: requested {refused[:3]}")
        if "\\(" in text or "\\[" in text:
            problems.append(f"{name}: raw maths left in the text")
        if has_maths and typeset == 0:
            problems.append(f"{name}: no formula typeset")
        page.screenshot(path=str(tmp_path / (name.replace("/", "_") + ".png")), full_page=False)
        page.close()
    assert not problems, "\n".join(problems)


# JavaScript run on a built page: the raw TeX left in the article's rendered text (outside
# code), the maths that holds prose, and every element that sticks out of the article without
# a scroll container between them.
_PAGE_PROBLEMS = r"""() => {
  const article = document.querySelector('article') || document.body;
  const found = [];
  const walker = document.createTreeWalker(article, NodeFilter.SHOW_TEXT);
  const raw = /\\\(|\\\[|\$\$|_\{|\^\{|\\mathrm/;
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (el.closest('pre, code, .highlight, mjx-container, script, style, .cell_input')) continue;
    if (raw.test(n.textContent)) found.push('raw TeX: ' + n.textContent.trim().slice(0, 80));
  }
  for (const m of article.querySelectorAll('mjx-container')) {
    const tex = (m.querySelector('mjx-assistive-mml math') || {}).textContent || '';
    const src = m.getAttribute('data-tex') || '';
    // prose inside maths: four or more words of three letters or more in a row, as
    // MathJax typesets them (single italic letters), i.e. long runs of mi elements
    const letters = [...m.querySelectorAll('mjx-mi')].map(x => x.textContent).join('');
    if (/[a-z]{4,}\s+[a-z]{4,}\s+[a-z]{4,}/i.test(src) || letters.length > 40)
      found.push('prose in maths: ' + (src || tex).slice(0, 80));
  }
  const box = article.getBoundingClientRect();
  for (const el of article.querySelectorAll('*')) {
    const r = el.getBoundingClientRect();
    if (r.width === 0 || r.right <= box.right + 1) continue;
    let scrolled = false;
    for (let p = el.parentElement; p && p !== article; p = p.parentElement) {
      const o = getComputedStyle(p).overflowX;
      if (o === 'auto' || o === 'scroll' || o === 'hidden') { scrolled = true; break; }
    }
    const own = getComputedStyle(el).overflowX;
    if (!scrolled && !(own === 'auto' || own === 'scroll'))
      found.push('too wide: <' + el.tagName.toLowerCase() + ' class="' + el.className + '"> '
                 + Math.round(r.right - box.right) + ' px past the column');
  }
  return [...new Set(found)].slice(0, 12);
}"""


@SITE
@pytest.mark.parametrize("width", [1280, 390])
def test_every_built_page_renders_its_maths_and_fits_its_column(browser, tmp_path, width):
    """Every notebook page, the findings page and every API page, at a desktop (1280 px) and
    a phone (390 px) width: no raw TeX in the rendered text, no maths span holding prose, no
    element wider than the article unless inside a scroll container."""
    from test_docs import built_site
    site = built_site()[0]
    pages = ["findings.html", *[f"notebooks/{p.name}" for p in sorted((site / "notebooks").glob("*.html"))],
             *[f"api/{p.name}" for p in sorted((site / "api").glob("*.html"))]]
    problems = []
    for name in pages:
        page = browser.new_page(viewport={"width": width, "height": 900})
        page.goto((site / name).as_uri())
        page.wait_for_load_state("load")
        page.wait_for_function("() => !window.MathJax || (MathJax.startup && MathJax.startup.promise)",
                               timeout=30_000)
        page.evaluate("() => window.MathJax ? MathJax.startup.promise : null")
        for problem in page.evaluate(_PAGE_PROBLEMS):
            problems.append(f"{name} at {width} px: {problem}")
        page.close()
    assert not problems, "\n".join(problems)


def _serve(folder):
    """Serve ``folder`` over HTTP on 127.0.0.1 (a daemon thread); returns its address."""
    import functools
    import http.server
    import threading
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    handler.log_message = lambda *a, **k: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return f"http://127.0.0.1:{server.server_address[1]}"


@SITE
def test_site_pages_log_no_console_error_show_one_search_field_and_download_the_notebook(browser, tmp_path):
    """At 1280 px: no page logs a console error (the theme's "Got invalid theme mode" among
    them), each shows one search field (the header's), and a notebook page's download link
    saves the executed notebook as a file instead of opening its JSON."""
    from test_docs import built_site
    site = built_site()[0]
    problems = []
    for name in ("index.html", "findings.html", "notebooks/06-example2-model-correction.html"):
        page = browser.new_page(viewport={"width": 1280, "height": 900}, accept_downloads=True)
        errors = []
        page.on("console", lambda m, errors=errors: errors.append(m.text) if m.type == "error" else None)
        page.goto((site / name).as_uri())
        page.wait_for_load_state("load")
        page.wait_for_timeout(500)
        searches = page.evaluate("""() => [...document.querySelectorAll(
            '.search-button-field, .search-button, input[type=search]')]
            .filter(e => { const r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0; })
            .filter(e => !e.closest('.bd-search, .search-button__wrapper, dialog')).length""")
        if errors:
            problems.append(f"{name}: console errors {errors[:3]}")
        if searches != 1:
            problems.append(f"{name}: {searches} search fields shown")
        page.screenshot(path=str(tmp_path / (name.replace("/", "_") + ".png")), full_page=False)
        if name.startswith("notebooks/"):
            stem = name.split("/")[1][:-5]
            page.close()
            # a browser honours "download" on a served site (same origin; a file:// page is
            # its own opaque origin): served here from 127.0.0.1, as a web server serves it
            page = browser.new_page(viewport={"width": 1280, "height": 900}, accept_downloads=True)
            page.goto(f"{_serve(site)}/{name}")
            page.wait_for_load_state("load")
            link = page.locator("p.nb-download a[download]").first
            with page.expect_download(timeout=30_000) as info:
                link.click()
            download = info.value
            saved = tmp_path / download.suggested_filename
            download.save_as(saved)
            import json
            nb = json.loads(saved.read_text(encoding="utf-8"))
            if download.suggested_filename != f"{stem}.ipynb":
                problems.append(f"{name}: the download is named {download.suggested_filename}")
            if not any(c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code"):
                problems.append(f"{name}: the downloaded notebook has no outputs")
        page.close()
    assert not problems, "\n".join(problems)
