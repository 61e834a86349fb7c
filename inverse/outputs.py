"""Write an inverse run as OpenSim storage files and PNG plots (one of each per quantity)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jawport.inverse.controller import InverseResult
from jawport.porting.formats.storage import write_storage

AXES = ("x", "y", "z")


def storage_tables(result: InverseResult) -> dict[str, dict[str, np.ndarray]]:
    """Column tables keyed by file stem: activations, reaction_forces, tracking."""
    tracking = {f"tracked_{a}": result.tracked_m[:, k] for k, a in enumerate(AXES)}
    tracking |= {f"target_{a}": result.target_m[:, k] for k, a in enumerate(AXES)}
    tracking |= {f"goal_{name}": result.force_goals_n[:, k] for k, name in enumerate(result.force_goal_names)}
    return {
        "activations": dict(zip(result.muscle_names, result.activations.T)),
        "reaction_forces": dict(zip(result.constraint_names, result.constraint_forces_n.T)),
        "tracking": tracking,
    }


UNITS = {"activations": "activation", "reaction_forces": "force [N]", "tracking": "position [m] / goal [N]"}


def write_outputs(result: InverseResult, folder: Path) -> list[Path]:
    """activations.sto, reaction_forces.sto, tracking.sto and a .png of each in ``folder``."""
    return write_tables(result.scenario, result.times_s, storage_tables(result), folder)


def write_tables(scenario: str, times, tables: dict[str, dict[str, np.ndarray]], folder: Path,
                 units: dict[str, str] = UNITS) -> list[Path]:
    """One ``<stem>.sto`` and ``<stem>.png`` per table (file stem -> columns) in ``folder``."""
    written = []
    for stem, columns in tables.items():
        written.append(write_storage(Path(folder) / f"{stem}.sto", f"{scenario} {stem}", times, columns))
        written.append(_plot(Path(folder) / f"{stem}.png", times, columns, f"{scenario}: {stem}", units[stem]))
    return written


def _plot(path: Path, times, columns: dict[str, np.ndarray], title: str, ylabel: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 4.5))
    axes = figure.add_subplot()
    axes.set_prop_cycle(color=matplotlib.colormaps["tab20"].colors)
    for label, values in columns.items():
        if np.any(np.abs(values) > 1e-6):
            axes.plot(times, values, label=label)
    axes.set_xlabel("time [s]")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    if axes.lines:
        axes.legend(fontsize=7, ncol=3)
    figure.savefig(path, dpi=100)
    return path
