#!/usr/bin/env python3
"""Whether two conversion folders hold the same model: every file byte for byte, and the same FMU C sources.

    python scripts/conversions_equal.py BEFORE_FOLDER AFTER_FOLDER

For a refactoring of the converter: convert before and after (``jawport convert --tmj KIND -o
FOLDER``, one folder per kind) and compare. The manifests are compared without what differs
between two trees or two days by design: the tool versions, the outputs' hashes (their files are
compared themselves) and the model folder's path. The FMU sources are generated from each
folder's ``.skel`` as ``jawport fmu build`` generates them. Prints each file that differs; exit 0
when none does, 1 otherwise, 2 when a folder cannot be read.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

MANIFEST = "manifest.json"


def manifest_facts(path: Path) -> dict:
    """The manifest without its tool versions, output hashes and model folder."""
    document = json.loads(path.read_text(encoding="utf-8"))
    for key in ("tools", "outputs"):
        document.pop(key, None)
    document.get("options", {}).pop("model_dir", None)
    return document


def folder_files(folder: Path) -> dict[str, object]:
    """File name -> bytes (the manifest: its facts) of every file of a conversion folder."""
    return {path.name: manifest_facts(path) if path.name == MANIFEST else path.read_bytes()
            for path in sorted(folder.iterdir()) if path.is_file()}


def fmu_sources(folder: Path) -> dict[str, str]:
    """The FMU's C files generated from the conversion, by name."""
    from jawport.fmu.c_source import generate_sources
    from jawport.fmu.constants import jaw_constants
    from jawport.porting.conversion import port_spec_from

    return generate_sources(jaw_constants(port_spec_from(folder))).files


def differences(before: Path, after: Path) -> list[str]:
    """What differs between two conversion folders, one line each."""
    found = []
    for what, read in (("file", folder_files), ("FMU source", fmu_sources)):
        a, b = read(before), read(after)
        found += [f"{what} {name}: only in {before if name in a else after}" for name in sorted(set(a) ^ set(b))]
        found += [f"{what} {name} differs" for name in sorted(set(a) & set(b)) if a[name] != b[name]]
    return found


def main(argv: list[str] | None = None) -> int:
    arguments = sys.argv[1:] if argv is None else argv
    if len(arguments) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    from jawport.ground.errors import JawportError

    before, after = map(Path, arguments)
    try:
        found = differences(before, after)
    except (OSError, JawportError) as error:
        print(f"conversions_equal: error: {error}", file=sys.stderr)
        return 2
    for line in found:
        print(line)
    print(f"{before} and {after}: {'the same' if not found else f'{len(found)} differences'}")
    return 0 if not found else 1


if __name__ == "__main__":
    raise SystemExit(main())
