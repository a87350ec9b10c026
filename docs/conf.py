"""Sphinx configuration of the nmpc-teach site.

Build it from the checkout's root (warnings are errors)::

    python -m sphinx -W -b html docs docs/_build/html

The notebooks (``notebooks/*.ipynb``, stored without outputs) are copied into
``docs/notebooks/`` and executed by myst-nb at build time, at full length; with
``NMPC_TEACH_FAST=1`` in the environment they run in fast mode (the test suite's short
runs). The API pages (``docs/api/``) are generated here from the package: one page per
public module. Both folders are generated and not stored.
"""

import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))

import apipages  # noqa: E402  (docs/_ext)

# The executed notebooks keep no progress bar: a bar frozen in a static page is residue
# (``nmpc_teach.simulation.progress_bar`` reads this; the kernels inherit the environment).
os.environ["NMPC_TEACH_PROGRESS"] = "0"
# The site runs what a notebook's Run All leaves for when asked: 06's sweeps (claims map,
# thresholds, fold, H_h and plant studies), 08's and 10's full-size ensembles
# (``nmpc_teach.site_build`` reads this; fast mode keeps its short runs either way).
os.environ["NMPC_TEACH_SITE"] = "1"

project = "nmpc-teach"
author = "the nmpc-teach authors"
copyright = "the nmpc-teach authors"
release = version = __import__("nmpc_teach").__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",   # MathJax served from the site's _static/: no CDN
    "sphinx.ext.viewcode",      # "[source]" links on the API pages
    "sphinx_codeautolink",      # names in the notebooks' code cells link to the API
    "sphinx_design",            # the gallery's cards
    "numpydoc",
    "paperlinks",
    "apilinks",                 # names in the notebooks' text link to the API
    "findings",                 # numbers of the findings pages, computed at build time
    "gallery",                  # the landing page's cards, each with its notebook's figure
    "downloads",                # each notebook page's .ipynb: the executed notebook, saved as a file
    "kernels",                  # the notebooks' kernels over IPC: no TCP warning in the log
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
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "substitution"]
myst_heading_anchors = 3
# notebooks' markdown links to each other (``01-predictor.ipynb``) become page links
myst_all_links_external = False

# -- API: autodoc + numpydoc ----------------------------------------------------------
# the pages name their members (apipages.py): a dataclass field is listed once, in the
# class's numpydoc "Attributes", not again as an empty autodoc entry
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# code cells: the notebooks import their names in the first cells; link them all
codeautolink_concat_default = True

# -- HTML -----------------------------------------------------------------------------
# The repository's public address, if it has one: NMPC_TEACH_REPOSITORY_URL=https://...
# (the header then links it). Without it the header's link goes to the site's own page on
# getting the code (repository.md), so that no page names another host.
repository_url = os.environ.get("NMPC_TEACH_REPOSITORY_URL", "").strip()
html_theme = "sphinx_book_theme"
html_title = "nmpc-teach"
html_static_path = ["_static"]
html_css_files = ["nmpc-teach.css"]
html_theme_options = {
    "show_toc_level": 2,
    "home_page_in_toc": True,
    "use_download_button": True,      # each notebook's page offers its .ipynb
    "repository_url": repository_url,
    "use_repository_button": bool(repository_url),
}
# the colour mode the theme's first script sets (without it the theme logs "Got invalid
# theme mode" on every page); the header's button still switches it
html_context = {"default_mode": "light"}
# the left sidebar: the site's name and the contents; search is the header's button (the
# theme's default also puts a search field here: two search boxes on every page)
html_sidebars = {"**": ["navbar-logo.html", "icon-links.html", "sbt-sidebar-nav.html"]}
myst_substitutions = {"repository_url": repository_url or "(not published: ask whoever gave you this site)"}
html_last_updated_fmt = None
# the sources are copied; a notebook's copy is then replaced by the executed notebook
# (docs/_ext/downloads.py): its download holds the outputs the page shows
html_copy_source = True
html_sourcelink_suffix = ""
