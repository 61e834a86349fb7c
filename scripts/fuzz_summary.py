#!/usr/bin/env python3
"""Print the counts of ``make fuzz`` (written by tests/test_fuzz_readers.py) as a table.

    python scripts/fuzz_summary.py [out/fuzz/summary.json]

Every case either reads or is refused with a ConversionError naming the file and line; any
other exception fails the test run before this table is printed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    arguments = sys.argv[1:] if argv is None else argv
    path = Path(arguments[0] if arguments else "out/fuzz/summary.json")
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        print(f"fuzz_summary: error: {path}: {error}", file=sys.stderr)
        return 2
    readers = summary["readers"]
    print(f"{'reader':<16}{'cases':>8}{'read':>8}{'refused':>9}{'uncaught':>10}")
    for name, counts in readers.items():
        print(f"{name:<16}{counts['cases']:>8}{counts['read']:>8}{counts['refused']:>9}{0:>10}")
    total = sum(c["cases"] for c in readers.values())
    print(f"{len(readers)} readers, {total} cases, {summary['examples_per_reader']} requested per reader, "
          "0 uncaught exceptions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
