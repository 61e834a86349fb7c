"""OpenSim storage (``.sto``) files: a header, then a time column and named data columns."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from jawport.errors import ConversionError
from jawport.staging import write_bytes_atomically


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
    """Read a storage file written by :func:`write_storage` (or by OpenSim): time, columns."""
    path = Path(path)
    lines = path.read_text().splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    except StopIteration:
        raise ConversionError("missing 'endheader'", path) from None
    labels = lines[end + 1].split("\t")
    table = np.loadtxt(lines[end + 2:], ndmin=2) if len(lines) > end + 2 else np.zeros((0, len(labels)))
    return table[:, 0], {label: table[:, k] for k, label in enumerate(labels) if k > 0}
