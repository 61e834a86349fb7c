"""Argument types of the command line: values refused by argparse with one line, before any work."""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_number(text: str) -> float:
    """A finite number greater than 0 (durations, time steps)."""
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def non_negative_number(text: str) -> float:
    """A finite number of at least 0 (weights)."""
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number of at least 0, got {text!r}")
    return value


def _whole_number(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None


def positive_integer(text: str) -> int:
    """A whole number of at least 1."""
    value = _whole_number(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, got {text!r}")
    return value


def non_negative_integer(text: str) -> int:
    """A whole number of at least 0 (counts: workers, retries)."""
    value = _whole_number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 0, got {text!r}")
    return value


def existing_folder(text: str) -> Path:
    """A folder that exists."""
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: no such folder")
    return path


class PlainDescriptionFormatter(argparse.RawDescriptionHelpFormatter):
    """A command's docstring as its ``--help`` description, line breaks kept and reStructuredText's
    inline-literal marks (double backquotes) dropped: a terminal shows the text, not its markup."""

    def _fill_text(self, text, width, indent):
        return super()._fill_text(text.replace("``", ""), width, indent)


def excitation(text: str) -> tuple[str, float]:
    """MUSCLE=VALUE (a muscle or muscle group) with VALUE in [0, 1]."""
    name, equals, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not equals or not name or number is None or not 0 <= number <= 1:
        raise argparse.ArgumentTypeError(f"expected MUSCLE=VALUE with VALUE in [0, 1], got {text!r}")
    return name, number
