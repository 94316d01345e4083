"""Render a :class:`~mtshapelets.report.model.ReportDocument` through Jinja2 templates.

The templates are package data, ``mtshapelets/report/templates/``:
``report.html.j2`` (with ``style.css`` inlined) and ``report.md.j2``.  HTML
is autoescaped: every string of the model is text, never markup; the only
markup added is ``<code>`` for Markdown-style `code` spans (of the escaped
text).  The HTML embeds each figure as a base64 ``data:`` URI, so the page
opens offline; the Markdown links the PNG files.

Examples
--------
>>> from mtshapelets.report.model import Provenance, ReportDocument, Section, Table
>>> t = Table(("label", "n"), (("<push>", "3"),), notes=("see `model.json`",))
>>> doc = ReportDocument("A & B", (), (Section("s", "Counts", tables=(t,)),),
...                      Provenance.now())
>>> page = render_html(doc, ".")
>>> "<title>A &amp; B</title>" in page, "&lt;push&gt;" in page, "<code>model.json</code>" in page
(True, True, True)
>>> print(render_markdown(doc).split("## Counts")[1].split("## Provenance")[0].strip())
| label | n |
|:--|--:|
| <push> | 3 |
<BLANKLINE>
see `model.json`
"""

from __future__ import annotations

import base64
import os
import re
from pathlib import Path

import jinja2
from markupsafe import Markup, escape

from mtshapelets.evaluation.tables import Table, format_table
from mtshapelets.report.model import Figure, ReportDocument

__all__ = ["render_html", "render_markdown"]

_CODE = re.compile(r"`([^`]+)`")


def _inline(text: str) -> Markup:
    """Escape ``text`` for HTML, turning Markdown `code` spans into ``<code>``."""
    return Markup(_CODE.sub(r"<code>\1</code>", str(escape(text))))


def _md_table(table: Table) -> str:
    """Lay out the cells of ``table`` as a Markdown table (the notes are the template's)."""
    return format_table(table.header, table.rows, "markdown", table.align)


def _md_alt(text: str) -> str:
    """Text safe inside the ``[...]`` of a Markdown image."""
    return re.sub(r"([\[\]\\])", r"\\\1", text)


def _environment(autoescape: bool) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("mtshapelets.report", "templates"),
        autoescape=autoescape,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["inline"] = _inline
    env.filters["md_table"] = _md_table
    env.filters["md_alt"] = _md_alt
    return env


def _data_uri(out_dir: Path, figure: Figure) -> str:
    data = base64.b64encode((out_dir / figure.file).read_bytes()).decode("ascii")
    return f"data:image/png;base64,{data}"


def render_html(doc: ReportDocument, out_dir: str | os.PathLike[str]) -> str:
    """Render the report as one self-contained HTML page (figures read from ``out_dir``)."""
    base = Path(out_dir)
    images = {f.file: _data_uri(base, f) for f in doc.figures}
    template = _environment(autoescape=True).get_template("report.html.j2")
    return template.render(doc=doc, images=images)


def render_markdown(doc: ReportDocument) -> str:
    """Render the report as Markdown, linking the figures' PNG files."""
    template = _environment(autoescape=False).get_template("report.md.j2")
    return template.render(doc=doc)
