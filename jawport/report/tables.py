"""Tables of the HTML page: a caption, column names and rows of plain values."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Table:
    table_id: str
    caption: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]


def table(table_id: str, caption: str, columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> Table:
    return Table(table_id, caption, tuple(columns), tuple(tuple(r) for r in rows))


def key_value_table(table_id: str, caption: str, values: dict) -> Table:
    return table(table_id, caption, ("item", "value"), [(k, v) for k, v in values.items()])
