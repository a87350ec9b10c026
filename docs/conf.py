"""Sphinx configuration of the nmpc-teach site.

Build it from the checkout's root (warnings are errors)::

    python -m sphinx -W -b html docs docs/_build/html

The notebooks (``notebooks/*.ipynb``, stored without outputs) are copied into
``docs/notebooks/`` and executed by myst-nb at build time, at full length; with
``NMPC_TEACH_FAST=1`` in the environment they run in fast mode (the test suite's short
runs). The API pages (``docs/api/``) are generated here from the package: one page per
public module. Both folders are generated and not stored.
"""

import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))

import apipages  # noqa: E402  (docs/_ext)

project = "nmpc-teach"
author = "the nmpc-teach authors"
copyright = "the nmpc-teach authors"
release = version = __import__("nmpc_teach").__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "paperlinks",
]

# -- sources: the notebooks are copied in, the API pages generated --------------------
def _sync(src, dst):
    """Copy ``src`` to ``dst`` only when it changed (keeps Sphinx's incremental build)."""
    if not dst.exists() or dst.read_bytes() != src.read_bytes():
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)


NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
for _nb in NOTEBOOKS:
    _sync(_nb, DOCS / "notebooks" / _nb.name)
for _old in (DOCS / "notebooks").glob("*.ipynb"):
    if not (ROOT / "notebooks" / _old.name).exists():
        _old.unlink()
apipages.write_pages(DOCS / "api")

exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"

# -- notebooks: executed at build time ------------------------------------------------
nb_execution_mode = "force"
nb_execution_timeout = 900            # per cell
nb_execution_raise_on_error = True    # a failing cell fails the build
nb_execution_show_tb = True
nb_execution_in_temp = False          # run in the notebook's own folder, as nbmake does
nb_merge_streams = True
# A dashboard's output carries its widget and a PNG of its first figure: a static page
# has no kernel, so it shows the PNG (ipywidgets would need a CDN and a live kernel).
nb_mime_priority_overrides = [
    ("html", "application/vnd.jupyter.widget-view+json", None),
    ("html", "application/vnd.jupyter.widget-state+json", None),
]
nb_ipywidgets_js = {}                 # so no page loads the widget manager from a CDN
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
# notebooks' markdown links to each other (``01-predictor.ipynb``) become page links
myst_all_links_external = False

# -- API: autodoc + numpydoc ----------------------------------------------------------
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# -- HTML -----------------------------------------------------------------------------
html_theme = "sphinx_book_theme"
html_title = "nmpc-teach"
html_static_path = ["_static"]
html_css_files = ["nmpc-teach.css"]
html_theme_options = {
    "show_toc_level": 2,
    "home_page_in_toc": True,
    "use_download_button": True,
}
html_last_updated_fmt = None
html_copy_source = False
