"""The README's pictures of the headline results, drawn again from a report's ``report.json``.

    .venv/bin/python scripts/readme_figures.py out/report/report.json -o docs/images

Each figure is the report's own (its section's ``plots`` on the figures ``report.json`` holds),
written as ``<plot id>.png`` (an animation as ``.gif``): the ports and the replica in maximal
opening, ArtiSynth's stiffness recording beside every engine, the QP beside OpenSim's Static
Optimization on Arm26, the jaw QP beside ArtiSynth's own inverse run, and the whole jaw-and-hyoid
model in ``leftchew/`` (at rest, at maximal gape, at mid-chew, and one chewing cycle animated).
``make results-table`` runs it with the README's table.
"""

from __future__ import annotations

import argparse
import base64
import importlib
import json
from pathlib import Path

# (report section, plot id) of the README's figures.
FIGURES = (
    ("forward", "plot-forward-maximal-opening"),
    ("artisynth_recordings", "plot-artisynth-recording"),
    ("opensim_inverse", "plot-opensim-inverse-so"),
    ("opensim_inverse", "plot-opensim-inverse-artisynth"),
    ("chewing", "plot-model-leftchew"),
    ("chewing", "plot-model-cycle-leftchew"),
)


def figures_of(report: dict) -> dict[str, tuple[bytes, str]]:
    """Plot id -> the image (bytes, format) of every figure of :data:`FIGURES` the report holds the
    figures of."""
    from jawport.report.builder import SECTION_MODULES

    modules = dict(SECTION_MODULES)
    found = {}
    for section in dict.fromkeys(section for section, _ in FIGURES):
        data = report["sections"].get(section)
        if not isinstance(data, dict) or "missing" in data:
            continue
        wanted = {plot_id for name, plot_id in FIGURES if name == section}
        for plot in importlib.import_module(modules[section]).plots(data):
            if plot.plot_id in wanted:
                found[plot.plot_id] = base64.b64decode(plot.image_base64), plot.image_format
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("report", type=Path)
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args(argv)
    from jawport.ground.staging import write_bytes_atomically

    figures = figures_of(json.loads(args.report.read_text(encoding="utf-8")))
    for plot_id, (image, image_format) in figures.items():
        path = args.output / f"{plot_id}.{image_format}"
        write_bytes_atomically(path, image)
        print(f"{path}: the report's figure {plot_id}")
    missing = [plot_id for _, plot_id in FIGURES if plot_id not in figures]
    if missing:
        print(f"not in the report: {', '.join(missing)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
