"""The tables the benchmark scripts print: aligned columns, or Markdown rows to paste.

Each script takes ``--markdown`` and prints its table as the README and the docs
show it; rows are printed as they are measured::

    from table import Table
    table = Table([("scenario", 8, "s"), ("grasps/s", 10, ",.0f")], markdown=args.markdown)
    table.header()
    table.row("1", 975512.3)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

#: A column: its title, its width in aligned output, and the format of its values
#: (``format(value, spec)``; a value that is a string is printed as it is). Columns are
#: right-aligned, those whose spec starts with ``<`` left-aligned.
Column = tuple[str, int, str]


class Table:
    """Print a header and rows, aligned or as Markdown."""

    def __init__(self, columns: Sequence[Column], *, markdown: bool = False) -> None:
        self.columns = list(columns)
        self.markdown = markdown

    def _line(self, cells: Sequence[str]) -> str:
        if self.markdown:
            return "| " + " | ".join(cells) + " |"
        return " ".join(f"{c:{'<' if spec.startswith('<') else '>'}{w}}"
                        for c, (_, w, spec) in zip(cells, self.columns, strict=True))

    def header(self) -> None:
        """Print the column titles (and Markdown's rule under them)."""
        print(self._line([name for name, _, _ in self.columns]))
        if self.markdown:
            print("|" + "---|" * len(self.columns))

    def row(self, *values: Any) -> None:
        """Print one row: ``values`` in column order, formatted by each column's spec."""
        if len(values) != len(self.columns):
            raise ValueError(f"{len(values)} values for {len(self.columns)} columns")
        cells = [v if isinstance(v, str) else format(v, spec)
                 for v, (_, _, spec) in zip(values, self.columns, strict=True)]
        print(self._line(cells), flush=True)
