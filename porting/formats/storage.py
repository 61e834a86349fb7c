"""OpenSim storage (``.sto``) files: a header, then a time column and named data columns."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from jawport.errors import ConversionError
from jawport.staging import write_bytes_atomically
from jawport.text_lines import SourceLine, parse_float, read_lines


def storage_text(name: str, times, columns: dict[str, Sequence[float]], in_degrees: bool = False) -> str:
    """The text of an OpenSim 4 storage file with one column per entry of ``columns``."""
    times = np.asarray(times, dtype=float)
    data = [np.asarray(values, dtype=float) for values in columns.values()]
    for label, values in zip(columns, data):
        if values.shape != times.shape:
            raise ValueError(f"column {label!r} has {values.size} rows, time has {times.size}")
    header = [
        name,
        "version=1",
        f"nRows={times.size}",
        f"nColumns={len(columns) + 1}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        "endheader",
        "\t".join(["time", *columns]),
    ]
    rows = ["\t".join(f"{v:.10g}" for v in row) for row in np.column_stack([times, *data])]
    return "\n".join(header + rows) + "\n"


def write_storage(path: Path, name: str, times, columns: dict[str, Sequence[float]],
                  in_degrees: bool = False) -> Path:
    write_bytes_atomically(Path(path), storage_text(name, times, columns, in_degrees).encode())
    return Path(path)


def read_storage(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read a storage file written by :func:`write_storage` (or by OpenSim): time, columns.

    The header ends at ``endheader``; the next non-blank line holds the labels (tab-separated,
    or white-space separated without a tab), ``time`` first, none twice; then one row of
    finite numbers per line, times increasing. Anything else is a ConversionError at its line.
    """
    path = Path(path)
    lines = read_lines(path)
    end = next((k for k, line in enumerate(lines) if line.strip() == "endheader"), None)
    if end is None:
        raise ConversionError("missing 'endheader' (expected an OpenSim storage header)", path, max(len(lines), 1))
    label_index = next((k for k in range(end + 1, len(lines)) if lines[k].strip()), None)
    if label_index is None:
        raise ConversionError("expected a line of column labels after 'endheader'", path, end + 1)
    labels = _storage_labels(path, lines[label_index], label_index + 1)
    rows = []
    for index in range(label_index + 1, len(lines)):
        fields = lines[index].split()
        if not fields:
            continue
        line = SourceLine(path, index + 1, tuple(fields))
        if len(fields) != len(labels):
            raise line.error(f"expected {len(labels)} numbers (time and {len(labels) - 1} columns), found {len(fields)}")
        row = [parse_float(field, line, labels[k]) for k, field in enumerate(fields)]
        if rows and not row[0] > rows[-1][0]:
            raise line.error(f"time {row[0]:g} s does not follow the previous row's {rows[-1][0]:g} s")
        rows.append(row)
    table = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    return table[:, 0], {label: table[:, k] for k, label in enumerate(labels) if k > 0}


def _storage_labels(path: Path, text: str, number: int) -> list[str]:
    labels = [label.strip() for label in text.split("\t")] if "\t" in text else text.split()
    labels = [label for label in labels if label]
    if not labels or labels[0].lower() != "time":
        raise ConversionError(f"expected the first column label 'time', found {(labels or [''])[0]!r}", path, number)
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise ConversionError(f"repeated column label(s) {', '.join(repeated)}", path, number)
    return labels
