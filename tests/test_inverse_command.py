"""``jawport inverse``: storage files named after muscles and constraints, plots, errors."""

from __future__ import annotations

import cvxpy  # noqa: F401 - a test dependency: its absence fails the run
import dartpy  # noqa: F401 - a test dependency: its absence fails the run
import numpy as np
import pytest

from jawport.cli import main  # noqa: E402
from jawport.porting.formats.storage import read_storage  # noqa: E402


def test_toy_command_writes_storage_and_plots(tmp_path, capsys):
    out = tmp_path / "toy"
    assert main(["inverse", "toy", "--step", "0.05", "-o", str(out)]) == 0
    for stem in ("activations", "reaction_forces", "tracking"):
        assert (out / f"{stem}.sto").is_file()
        assert (out / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    times, activations = read_storage(out / "activations.sto")
    assert list(activations) == [f"muscle{k}" for k in range(1, 7)]
    assert times[-1] == pytest.approx(5.0)
    _, forces = read_storage(out / "reaction_forces.sto")
    assert list(forces) == ["plane"]
    assert forces["plane"][-1] == pytest.approx(50.0, abs=1.0)
    _, tracking = read_storage(out / "tracking.sto")
    assert tracking["tracked_y"][-1] == pytest.approx(0.5, abs=0.01)


def test_storage_files_load_in_opensim(tmp_path):
    import opensim
    out = tmp_path / "toy"
    assert main(["inverse", "toy", "--step", "0.1", "-o", str(out)]) == 0
    table = opensim.TimeSeriesTable(str(out / "activations.sto"))
    assert list(table.getColumnLabels()) == [f"muscle{k}" for k in range(1, 7)]
    assert table.getNumRows() == 50
    assert np.isfinite(table.getDependentColumn("muscle3").to_numpy()).all()


def test_negative_weight_is_a_one_line_error(tmp_path, capsys):
    assert main(["inverse", "toy", "--weight", "-1", "-o", str(tmp_path / "x")]) == 2
    assert "--weight must be a non-negative number" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
