"""Each notebook page's download: the executed notebook, as a file download.

The theme's download menu links the page's source in ``_sources/`` (there the stored
notebook, without outputs) and opens it in the browser, where a ``.ipynb`` shows as raw
JSON. Here, when the build has finished, each notebook's copy in ``_sources/`` is replaced
by the notebook as the site executed it (myst-nb's executed copy, or the outputs it took
from its cache), so the download holds the outputs shown on the page; every page of a
notebook gets a visible download link under its title, and the links carry the HTML
``download`` attribute (``_static/nmpc-teach-downloads.js`` sets it on the theme's menu
entry), so that a browser saves the file instead of opening it.
"""

from pathlib import Path

from docutils import nodes

NOTEBOOK_DIR = "notebooks"


def _is_notebook(app, docname):
    return docname.startswith(f"{NOTEBOOK_DIR}/") and Path(app.srcdir, f"{docname}.ipynb").exists()


def executed(app, docname):
    """The notebook ``docname`` with the outputs the site shows (None: none found)."""
    import nbformat
    path = Path(app.outdir).parent / "jupyter_execute" / f"{docname}.ipynb"
    if not path.exists():
        return None
    nb = nbformat.read(path, as_version=4)
    if any(c.get("outputs") for c in nb.cells if c.cell_type == "code"):
        return nb
    if app.config.nb_execution_mode == "cache":       # outputs from the cache: merge them in
        from jupyter_cache import get_cache
        folder = app.config.nb_execution_cache_path or str(Path(app.outdir).parent / ".jupyter_cache")
        try:
            _, nb = get_cache(folder).merge_match_into_notebook(nb)
        except KeyError:
            return None
        return nb
    return None


def _link_under_title(app, doctree):
    """A visible download link under a notebook page's title."""
    docname = app.env.docname
    if not _is_notebook(app, docname):
        return
    name = Path(docname).name + ".ipynb"
    href = f"../_sources/{docname}.ipynb"
    html = (f'<p class="nb-download"><a class="reference download" href="{href}" download="{name}">'
            f'Download this notebook ({name}, with the outputs shown here)</a> '
            f'and run it yourself in JupyterLab (<a class="reference internal" '
            f'href="../setup.html">set-up</a>).</p>')
    section = next(iter(doctree.findall(nodes.section)), None)
    if section is None:
        return
    title = next(iter(section.findall(nodes.title)), None)
    at = section.index(title) + 1 if title is not None else 0
    section.insert(at, nodes.raw("", html, format="html"))


def _replace_sources(app, exception):
    """Each notebook's ``_sources/`` copy becomes the executed notebook."""
    if exception is not None or app.builder.format != "html":
        return
    import nbformat
    for docname in sorted(app.env.found_docs):
        if not _is_notebook(app, docname):
            continue
        nb = executed(app, docname)
        target = Path(app.outdir) / "_sources" / f"{docname}.ipynb"
        if nb is not None and target.parent.exists():
            nbformat.write(nb, target)


def setup(app):
    app.connect("doctree-read", _link_under_title)
    app.connect("build-finished", _replace_sources)
    app.add_js_file("nmpc-teach-downloads.js")
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
