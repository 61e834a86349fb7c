"""Line-oriented reading shared by the ArtiSynth text readers: comments, quoting, locations."""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

from jawport.errors import ConversionError


@dataclass(frozen=True)
class SourceLine:
    """The fields of one non-empty, non-comment line and where it came from."""

    path: Path
    number: int
    fields: tuple[str, ...]

    def error(self, message: str) -> ConversionError:
        return ConversionError(message, self.path, self.number)


def read_text(path: Path) -> str:
    """Read a UTF-8 text file, turning a missing or unreadable file into a ConversionError."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConversionError("file not found", path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConversionError(f"cannot read file ({exc})", path) from None


def source_lines(path: Path) -> list[SourceLine]:
    """Split a file into lines of shell-like fields, dropping blanks and ``#`` comments."""
    lines = []
    for number, raw in enumerate(read_text(path).splitlines(), start=1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        try:
            fields = tuple(shlex.split(text))
        except ValueError as exc:
            raise ConversionError(f"cannot split line ({exc})", path, number) from None
        lines.append(SourceLine(Path(path), number, fields))
    return lines


def parse_float(text: str, line: SourceLine, what: str) -> float:
    """A finite float, or a ConversionError naming what was expected."""
    try:
        value = float(text)
    except ValueError:
        raise line.error(f"expected a number for {what}, found {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise line.error(f"expected a finite number for {what}, found {text!r}")
    return value
