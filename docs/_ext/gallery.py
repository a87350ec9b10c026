"""The landing page's gallery: one card per notebook, with the notebook's own figure.

The directive ``{notebook-gallery}`` writes a card for every notebook of ``docs/notebooks/``
(a notebook added there gets its card). A card's title, text, figure and alt text come from
the notebook's metadata::

    "nmpc_teach": {"card": {"title": "The predictor", "summary": "...",
                            "figure": "<id of the cell whose first figure the card shows>",
                            "alt": "what that figure shows"}}

and its image is that figure as the executed notebook on the site shows it (a PNG output, or
a dashboard's inline PNG), scaled down to a thumbnail. Without the metadata a card takes the
title from the notebook's first heading and the notebook's first figure, with an alt text
that says only that. The index is read after the notebooks (``env-before-read-docs``), so
that their executed figures exist when the cards are made.
"""

import base64
import io
import json
import re
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList

DOCS = Path(__file__).resolve().parents[1]
GALLERY = DOCS / "_generated" / "gallery"
NOTEBOOK_DIR = "notebooks"
THUMB_WIDTH = 640          # px: three cards a row at 1280 px, sharp on a 2x screen
DATA_PNG = re.compile(r"data:image/png;base64,([A-Za-z0-9+/=\s]+)")


def notebooks(srcdir):
    """The notebooks of the site, ``NN-name.ipynb`` in ``docs/notebooks/``, in order."""
    return sorted((Path(srcdir) / NOTEBOOK_DIR).glob("[0-9][0-9]-*.ipynb"))


def card_of(path):
    """The card's settings of the notebook at ``path``: ``title``, ``summary``, ``figure`` (a
    cell id or None), ``alt`` (None: the generic one), from its metadata or its heading."""
    nb = json.loads(Path(path).read_text(encoding="utf-8"))
    card = dict((nb.get("metadata", {}).get("nmpc_teach") or {}).get("card") or {})
    if not card.get("title"):
        heading = next((line[2:].strip() for c in nb["cells"] if c["cell_type"] == "markdown"
                        for line in "".join(c["source"]).splitlines() if line.startswith("# ")), path.stem)
        card["title"] = re.sub(r"^\d\d\s*[—·-]\s*", "", heading)
    ids = [c.get("id") for c in nb["cells"]]
    card["cell"] = ids.index(card["figure"]) if card.get("figure") in ids else None
    if card.get("figure") and card["cell"] is None:
        raise ValueError(f"{path.name}: the card's figure cell {card['figure']!r} is not in the notebook")
    return card


def _pngs(node, srcdir):
    """The PNG images under ``node`` as bytes, in order (image files and inline data URIs)."""
    found = []
    for n in node.traverse(lambda x: isinstance(x, (nodes.image, nodes.raw))):
        if isinstance(n, nodes.image):
            uri = n.get("candidates", {}).get("*") or n["uri"]
            if uri.lower().endswith(".png"):
                path = Path(srcdir) / uri.lstrip("/")
                if path.exists():
                    found.append(path.read_bytes())
        else:
            found += [base64.b64decode(m.group(1)) for m in DATA_PNG.finditer(n.astext())]
    return found


def figure_of(doctree, cell, srcdir):
    """The first PNG of the cell at index ``cell`` of a notebook's doctree (None: the first
    PNG of the whole notebook), as bytes; None when it has none."""
    if cell is not None:
        for c in doctree.traverse(nodes.container):
            if c.get("nb_element") == "cell_code" and c.get("cell_index") == cell:
                shown = _pngs(c, srcdir)
                return shown[0] if shown else None
        return None
    shown = _pngs(doctree, srcdir)
    return shown[0] if shown else None


def thumbnail(png, width=THUMB_WIDTH):
    """``png`` scaled down to ``width`` pixels wide (unchanged when narrower), as PNG bytes."""
    from PIL import Image
    img = Image.open(io.BytesIO(png))
    if img.width > width:
        img = img.resize((width, round(img.height * width / img.width)), Image.LANCZOS)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return out.getvalue()


class NotebookGallery(Directive):
    """One sphinx-design card per notebook, each with its own figure."""

    has_content = False

    def run(self):
        env = self.state.document.settings.env
        srcdir = Path(env.srcdir)
        GALLERY.mkdir(parents=True, exist_ok=True)
        lines = ["::::{grid} 1 2 3 3", ":gutter: 3", ""]
        for path in notebooks(srcdir):
            docname = f"{NOTEBOOK_DIR}/{path.stem}"
            env.note_dependency(str(path))
            card = card_of(path)
            png = figure_of(env.get_doctree(docname), card["cell"], srcdir) \
                if docname in env.all_docs else None
            number = path.stem[:2]
            lines += [f":::{{grid-item-card}} {number} · {card['title']}", f":link: {docname}",
                      ":link-type: doc"]
            if png is not None:
                image = GALLERY / f"{path.stem}.png"
                image.write_bytes(thumbnail(png))
                alt = card.get("alt") or f"the first figure of notebook {number}"
                lines += [f":img-top: /{image.relative_to(srcdir).as_posix()}",
                          f":img-alt: {' '.join(alt.split())}"]
            lines += ["", card.get("summary", ""), ":::", ""]
        lines.append("::::")
        container = nodes.container(classes=["notebook-gallery"])
        self.state.nested_parse(StringList(lines, source="gallery"), self.content_offset, container)
        return [container]


def _index_last(app, env, docnames):
    """Read the pages with a gallery after the notebooks (their figures exist then)."""
    docnames.sort(key=lambda d: d == app.config.root_doc)


def setup(app):
    app.add_directive("notebook-gallery", NotebookGallery)
    app.connect("env-before-read-docs", _index_last)
    return {"parallel_read_safe": False, "parallel_write_safe": True, "version": "1"}
