"""Link the notebooks' mentions of the paper to the site's paper page.

The paper's text is not part of the repository (the project keeps it beside the checkout,
in ``shared/paper/``), so a link to the file would break in the site. This extension links
its sections by name instead: in every page but ``paper`` itself, ``Section II`` /
``Sec. II`` (I to VI) becomes a link to that section's entry on the paper page
(``paper.html#paper-section-ii``), and the path ``shared/paper/`` a link to the page.
"""

import re

from docutils import nodes

SECTION = re.compile(r"\b(Sec(?:tion|\.)\s+)(VI|IV|V|I{1,3})\b(?![\w-])")
PAPER_DOC = "paper"
SKIP = (nodes.reference, nodes.literal_block, nodes.literal, nodes.title, nodes.raw,
        nodes.math, nodes.math_block, nodes.FixedTextElement)


def _anchor(numeral):
    return f"paper-section-{numeral.lower()}"


def _inside(node, kinds):
    parent = node.parent
    while parent is not None:
        if isinstance(parent, kinds):
            return True
        parent = parent.parent
    return False


def link_sections(app, doctree, docname):
    """Replace section mentions by references (the ``doctree-resolved`` handler).

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The application.
    doctree : docutils.nodes.document
        The resolved page.
    docname : str
        Its name.
    """
    if docname == PAPER_DOC or app.builder.format != "html":
        return
    page = app.builder.get_relative_uri(docname, PAPER_DOC)
    for lit in list(doctree.findall(nodes.literal)):
        if lit.astext().rstrip("/") == "shared/paper" and not _inside(lit, (nodes.reference,)):
            ref = nodes.reference("", "", refuri=page, internal=True)
            lit.replace_self(ref)
            ref += lit
    for text in list(doctree.findall(nodes.Text)):
        if _inside(text, SKIP) or not SECTION.search(text):
            continue
        pieces, last = [], 0
        for m in SECTION.finditer(text):
            pieces.append(nodes.Text(text[last:m.start()]))
            ref = nodes.reference("", "", refuri=f"{page}#{_anchor(m.group(2))}", internal=True,
                                  classes=["paper-link"])
            ref += nodes.Text(m.group(0))
            pieces.append(ref)
            last = m.end()
        pieces.append(nodes.Text(text[last:]))
        text.parent.replace(text, [p for p in pieces if not (isinstance(p, nodes.Text) and not p)])


def setup(app):
    app.connect("doctree-resolved", link_sections)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
