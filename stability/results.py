"""The forms every result takes: a dict, a JSON string, a table, a notebook view, a DataFrame.

Each result class (a map, a chart, a locus, a simulation, the roots of a delay system)
writes one method, ``to_dict()``: the result as plain numbers, strings, lists and dicts,
the contract of its command's ``--json`` file.  Results with a table give it as CSV
(``table_csv()``: the band table of a map or a chart, the roots of ``delay-roots``, the
wear profile of a simulation).  :class:`ResultMixin` derives the rest from these two, the
same way for every class:

* ``to_json()``: the dict as a JSON string, written as the commands write it
  (:func:`stability.output.json_text`: a non-finite number is ``null``);
* ``to_dataframe()``: the table as a ``pandas.DataFrame`` (pandas is optional:
  ``pip install 'polywear[pandas]'``);
* ``_repr_html_()``: what a Jupyter notebook shows for the result, its one-line summary
  (``summary()`` or ``repr``) above its table.
"""
from __future__ import annotations

import csv
import html
import io

__all__ = ["ResultMixin", "HTML_ROWS", "SUMMARY_CHARS"]

#: Rows of a result's table shown in a notebook; the rest are counted below it
#: (``to_dataframe()`` has them all).
HTML_ROWS = 30
#: Characters of the summary line above the table (a dataclass's own repr can be pages long).
SUMMARY_CHARS = 400


class ResultMixin:
    """``to_json``, ``to_dataframe`` and the notebook view of a result, from its ``to_dict``.

    A subclass defines :meth:`to_dict`; one with a table defines :meth:`table_csv`
    (by default the ``bands_csv()`` of a result that has bands).
    """

    def to_dict(self) -> dict:
        """The result as a JSON-ready dict (the command's ``--json`` contract).

        Returns
        -------
        dict
            Numbers, strings, booleans, None, lists and dicts only.
        """
        raise NotImplementedError(f"{type(self).__name__} defines no to_dict()")

    def to_json(self, indent: int | None = None) -> str:
        """The result as a JSON string: :meth:`to_dict`, written as ``--json`` writes it.

        Parameters
        ----------
        indent : int, optional
            Indentation of nested items [spaces]; None (default) writes one compact line.

        Returns
        -------
        str
            JSON text; a non-finite number (a root that was not found, a growth that
            overflows) is ``null``.
        """
        from .output import json_text
        return json_text(self.to_dict(), indent=indent)

    def table_csv(self) -> str | None:
        """The result's table as CSV (one header line), or None for a result without one.

        Returns
        -------
        str or None
            By default ``bands_csv()`` where the result has bands.
        """
        bands = getattr(self, "bands_csv", None)
        return bands() if callable(bands) else None

    def _table(self) -> tuple[list[str], list[list[str]]] | None:
        """(header, rows) of :meth:`table_csv`, or None."""
        text = self.table_csv()
        if text is None:
            return None
        rows = list(csv.reader(io.StringIO(text)))
        return (rows[0], rows[1:]) if rows else ([], [])

    def to_dataframe(self):
        """The result's table (:meth:`table_csv`) as a pandas DataFrame.

        Returns
        -------
        pandas.DataFrame
            One column per CSV column, numbers as numbers.

        Raises
        ------
        TypeError
            The result has no table.
        ImportError
            pandas is not installed (``pip install 'polywear[pandas]'``).
        """
        text = self.table_csv()
        if text is None:
            raise TypeError(f"{type(self).__name__} has no table; to_dict() has its data")
        try:
            import pandas
        except ImportError:
            raise ImportError("to_dataframe() needs pandas, an optional dependency: "
                              "pip install 'polywear[pandas]'") from None
        return pandas.read_csv(io.StringIO(text))

    def _summary_line(self) -> str:
        """One line about the result: its ``summary()``'s first line, else its repr, at most
        :data:`SUMMARY_CHARS` characters."""
        summary = getattr(self, "summary", None)
        text = summary().splitlines()[0] if callable(summary) else repr(self)
        return text if len(text) <= SUMMARY_CHARS else text[:SUMMARY_CHARS - 4] + " ..."

    def _repr_html_(self) -> str:
        """The notebook view: the summary line, then the table (first :data:`HTML_ROWS` rows).

        Returns
        -------
        str
            An HTML fragment.
        """
        parts = [f"<p><code>{html.escape(self._summary_line())}</code></p>"]
        table = self._table()
        if table is not None:
            header, rows = table
            if not rows:
                parts.append("<p>(the table is empty)</p>")
            else:
                cells = lambda row, tag: "".join(f"<{tag}>{html.escape(c)}</{tag}>" for c in row)
                body = "".join(f"<tr>{cells([_short(c) for c in r], 'td')}</tr>" for r in rows[:HTML_ROWS])
                parts.append(f"<table><thead><tr>{cells(header, 'th')}</tr></thead>"
                             f"<tbody>{body}</tbody></table>")
                if len(rows) > HTML_ROWS:
                    parts.append(f"<p>... {len(rows) - HTML_ROWS} more rows (to_dataframe() or "
                                 "table_csv() has them all)</p>")
        return "<div>" + "".join(parts) + "</div>"


def _short(cell: str) -> str:
    """A table cell for reading: a float with 7 significant digits (the CSV keeps them all)."""
    if not any(c in cell for c in ".eE") or cell.lower() in ("true", "false"):
        return cell
    try:
        return f"{float(cell):.7g}"
    except ValueError:
        return cell
