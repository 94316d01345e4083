"""The report as data: sections of paragraphs, tables and figures, and its provenance.

:func:`~mtshapelets.report.build_report` builds one :class:`ReportDocument`
and renders it twice, to HTML and to Markdown
(:mod:`mtshapelets.report.render`); nothing in here knows either format.
Tables are :class:`~mtshapelets.evaluation.tables.Table` (string cells,
alignment, notes), figures name their PNG file relative to the report's
directory.

Examples
--------
>>> from mtshapelets.evaluation.tables import Table
>>> sec = Section("summary", "Data set", ("2 episodes",), (Table(("a",), (("1",),)),))
>>> doc = ReportDocument("demo", (), (sec,), Provenance.now(command="python"))
>>> [s.heading for s in doc.sections], doc.figures
(['Data set'], [])
"""

from __future__ import annotations

import datetime as _dt
import sys
from dataclasses import dataclass, field
from typing import Any

from mtshapelets.evaluation.tables import Table

__all__ = ["Figure", "Provenance", "ReportDocument", "Section", "Table"]


@dataclass(frozen=True)
class Figure:
    """One figure of the report.

    Parameters
    ----------
    key : str
        Identifier, unique in the report (``"threshold_push"``).
    group : str
        The figure group it belongs to (one of ``FIGURE_GROUPS``).
    file : str
        The PNG file, a POSIX path relative to the report's directory
        (``"figures/shapelets.png"``).
    title : str
        Short title (alt text, bold start of the caption).
    caption : str
        What the figure shows.
    """

    key: str
    group: str
    file: str
    title: str = ""
    caption: str = ""


@dataclass(frozen=True)
class Section:
    """A headed part of the report: paragraphs, then tables, then figures.

    Parameters
    ----------
    key : str
        Identifier (the HTML anchor).
    heading : str
        The section's title.
    paragraphs : tuple of str
        Text above the tables; Markdown-style `code` spans allowed.
    tables : tuple of Table
        Tables, each with its notes.
    figures : tuple of Figure
        Figures, laid out in a grid when there are several.
    """

    key: str
    heading: str
    paragraphs: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    figures: tuple[Figure, ...] = ()


def _versions() -> dict[str, str]:
    import numba
    import numpy
    import scipy

    from mtshapelets import __version__

    return {
        "mtshapelets": __version__,
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }


@dataclass(frozen=True)
class Provenance:
    """Where a report comes from: software, command, data, parameters, date.

    Parameters
    ----------
    versions : dict
        ``mtshapelets``, ``python``, ``numpy``, ``scipy`` and ``numba`` versions.
    created : str
        Creation time, ISO 8601 in UTC (``2026-12-20T12:00:00+00:00``).
    command : str
        The command line that made the report (empty for a library call).
    data_file : str or None
        The data file read, as given.
    data_sha256 : str or None
        SHA-256 of the data file's bytes.
    dataset_sha256 : str
        SHA-256 of the episodes' contents (series, labels, event times,
        dimension names, rate); the same for the same data in any file.
    parameters : dict
        What the results depend on: ``table1`` (the detector parameters and
        split of Table I), ``table2`` (Table II's parameters, fractions,
        modes), ``model`` (the figures' model) and ``seed``.
    """

    versions: dict[str, str]
    created: str
    command: str = ""
    data_file: str | None = None
    data_sha256: str | None = None
    dataset_sha256: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def now(cls, **kwargs: Any) -> Provenance:
        """Provenance stamped with the current time and the installed versions."""
        created = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        return cls(versions=_versions(), created=created, **kwargs)

    @property
    def version(self) -> str:
        """The version of mtshapelets that made the report."""
        return self.versions["mtshapelets"]

    def to_json_dict(self) -> dict[str, Any]:
        """Return the provenance as a JSON-ready dict."""
        return {
            "versions": dict(self.versions),
            "created": self.created,
            "command": self.command,
            "data_file": self.data_file,
            "data_sha256": self.data_sha256,
            "dataset_sha256": self.dataset_sha256,
            "parameters": self.parameters,
        }

    def table(self) -> Table:
        """Return the provenance as a two-column table (item, value) for the report."""
        rows = [("created (UTC)", self.created), ("command", self.command or "(library call)")]
        if self.data_file is not None:
            rows.append(("data file", self.data_file))
        if self.data_sha256 is not None:
            rows.append(("data file SHA-256", self.data_sha256))
        rows.append(("data set SHA-256", self.dataset_sha256))
        for name, value in self.parameters.items():
            rows.append((f"parameters: {name}", _format_value(value)))
        rows.extend((name, version) for name, version in self.versions.items())
        return Table(("item", "value"), tuple(rows), align="ll")


def _format_value(value: Any) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k}={_format_value(v)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_format_value(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class ReportDocument:
    """A whole report: title, introduction, sections, provenance.

    Parameters
    ----------
    title : str
        Title of the report.
    intro : tuple of str
        Paragraphs under the title.
    sections : tuple of Section
        The sections, in order.
    provenance : Provenance
        Where the report comes from (rendered as its last section).
    """

    title: str
    intro: tuple[str, ...]
    sections: tuple[Section, ...]
    provenance: Provenance

    @property
    def figures(self) -> list[Figure]:
        """Every figure, in report order."""
        return [f for s in self.sections for f in s.figures]

    def section(self, key: str) -> Section:
        """Return the section with ``key``; ``KeyError`` names the keys there are if none."""
        for s in self.sections:
            if s.key == key:
                return s
        raise KeyError(f"no section {key!r}; the report has {[s.key for s in self.sections]}")
