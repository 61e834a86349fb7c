"""Excitations over time: ArtiSynth's excitation probes as an OpenSim controls storage
(``jawport artisynth-probe --art``), checked against ArtiSynth's own record of the net excitations,
and the controls reader's one-line refusals."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from jawport.cli import main
from jawport.ground.errors import ConversionError
from jawport.models.shipped import artisynth_recordings_folder
from jawport.porting.artisynth.excitation_probes import art_excitations
from jawport.porting.artisynth.probe_bindings import bound_probe
from jawport.porting.formats.controls import read_controls

RECORDINGS = artisynth_recordings_folder()
FIXTURES = Path(__file__).parent / "fixtures"
EXCITATION_PROBES = FIXTURES / "excitation_probes"
CONTROLS = FIXTURES / "controls"
CHEWING = {"leftchew": "leftchew.art", "hingeopenchew": "1hingeopenchewtrans.art"}
PRINTED_HALF_UNIT = 0.005  # musclesExcitation.raw is written with %8.2f
# The recordings' first two samples (1 and 2 ms) are 0 for every muscle, also for probes that start at
# 0 s with a value of 0.015: a start-up of the recording's ArtiSynth, not a rule of its probes.
START_UP_S = 0.0025
# Measured: the largest difference from the third sample on, beyond the printed half unit (the
# cubic closers' steepest stretches, a few hundred microseconds' worth of their slope).
MAX_DIFFERENCE = {"leftchew": 0.00552, "hingeopenchew": 0.00582}
OUTSIDE_PRECISION = {"leftchew": 21, "hingeopenchew": 8}
JAW_ONLY_LACKS = {"leftchew": ["lpd", "rpd", "lsh", "rsh", "lsteh", "rsteh"],
                  "hingeopenchew": ["lpd", "rpd", "lsh", "rsh", "lsteh", "rsteh"]}


def recorded_and_read(folder: str, rule: str = "pre2014"):
    art = RECORDINGS / folder / CHEWING[folder]
    found = art_excitations(art, 0.001, rule)
    record = bound_probe(RECORDINGS / folder / "musclesExcitation.raw", art)
    pairs = {}
    for channel in record.channels:
        ours = found.excitations.get(channel.component, np.zeros(len(found.times_s)))
        pairs[channel.component] = (record.values[:, channel.first_column],
                                    np.interp(record.times_s, found.times_s, ours))
    return record.times_s, pairs, found


@pytest.mark.parametrize("folder", sorted(CHEWING))
def test_the_art_files_excitations_equal_artisynths_recorded_net_excitations(folder):
    times, pairs, _ = recorded_and_read(folder)
    after = times > START_UP_S
    differences = np.array([np.abs(ours - recorded)[after] for recorded, ours in pairs.values()])
    assert len(pairs) == 28
    assert np.max(differences) == pytest.approx(MAX_DIFFERENCE[folder], abs=1e-4)
    # within the printed precision (with 1e-4 for values on a rounding boundary): all but 21 of 28616
    # samples (leftchew), 8 of 28336 (hingeopenchew)
    assert np.sum(differences > PRINTED_HALF_UNIT + 1e-4) <= OUTSIDE_PRECISION[folder]
    assert np.sqrt(np.mean(differences ** 2)) < 0.01 / np.sqrt(12)  # no worse than the rounding itself
    for recorded, _ in pairs.values():
        assert np.all(recorded[~after] == 0.0)


@pytest.mark.parametrize("folder", sorted(CHEWING))
def test_current_artisynths_rule_holds_a_probe_after_its_stop_where_the_recording_reads_0(folder):
    times, pairs, _ = recorded_and_read(folder, rule="current")
    recorded, ours = pairs["rpd" if folder == "leftchew" else "lpd"]
    gap = np.max(np.abs(ours - recorded))
    assert gap == pytest.approx(0.08, abs=1e-3) and times[np.argmax(np.abs(ours - recorded))] == pytest.approx(1.001)


def test_exciters_expand_to_their_muscles_through_nested_groups():
    found = art_excitations(EXCITATION_PROBES / "group_exciter.art", 0.25)
    assert sorted(found.excitations) == sorted(f"{side}{m}" for side in "lr" for m in ("ad", "am", "pm", "gh"))
    for values in found.excitations.values():
        np.testing.assert_allclose(values, [0.1, 0.15, 0.2, 0.25, 0.3], atol=1e-12)


def test_artisynth_probe_art_writes_the_controls_and_names_the_muscles_the_jaw_only_model_lacks(tmp_path, capsys):
    out = tmp_path / "controls.sto"
    art = RECORDINGS / "leftchew" / "leftchew.art"
    assert main(["artisynth-probe", "--art", str(art), "-o", str(out), "--interpolation", "pre2014"]) == 0
    printed = capsys.readouterr().out
    assert "4 inactive left out: Right Thyrohyoid, Left Thyrohyoid, Right Omohyoid, Left Omohyoid" in printed
    assert f"kept, though the jaw-only model lacks them: {', '.join(JAW_ONLY_LACKS['leftchew'])}" in printed
    controls = read_controls(out)
    assert len(controls.labels) == 30 and controls.times_s[-1] == pytest.approx(1.252)
    assert "lth" not in controls.labels  # its probe is inactive
    _, pairs, found = recorded_and_read("leftchew")
    np.testing.assert_allclose(controls.values_at(found.times_s)[:, controls.labels.index("rsm")],
                               found.excitations["rsm"], atol=1e-9)


def test_opensim_reads_the_controls_as_its_own_storage(tmp_path):
    import opensim

    out = tmp_path / "controls.sto"
    assert main(["artisynth-probe", "--art", str(RECORDINGS / "leftchew" / "leftchew.art"), "-o", str(out)]) == 0
    table = opensim.TimeSeriesTable(str(out))
    assert table.getNumRows() == 1253 and list(table.getColumnLabels())[:2] == ["lat", "rat"]


BAD_ART = {"unknown_exciter.art": ("unknown_exciter.art", 2), "two_values.art": ("two_values.txt", 3),
           "only_inactive.art": ("only_inactive.art", 2), "driver_expression.art": ("driver_expression.art", 2),
           "missing_data.art": ("missing_data.art", 2)}


@pytest.mark.parametrize("fixture", sorted(BAD_ART))
def test_a_bad_excitation_art_is_one_line_naming_file_and_line_exit_2_and_no_output(fixture, tmp_path, capsys):
    out = tmp_path / "out" / "controls.sto"
    assert main(["artisynth-probe", "--art", str(EXCITATION_PROBES / fixture), "-o", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    named, line = BAD_ART[fixture]
    assert len(lines) == 1 and re.match(rf"^jawport: error: {re.escape(str(EXCITATION_PROBES / named))}:{line}: \S",
                                        lines[0])
    assert not (tmp_path / "out").exists()


BAD_CONTROLS = {"no_columns.sto": 4, "no_rows.sto": 4, "out_of_range.sto": 6, "named_twice.sto": 4,
                "truncated_row.sto": 6}


@pytest.mark.parametrize("fixture", sorted(BAD_CONTROLS))
def test_a_bad_controls_file_is_refused_at_its_line(fixture):
    with pytest.raises(ConversionError, match=rf"^{re.escape(str(CONTROLS / fixture))}:{BAD_CONTROLS[fixture]}: \S"):
        read_controls(CONTROLS / fixture)


def test_controls_interpolate_linearly_and_hold_their_end_rows_as_opensims_prescribed_controller():
    controls = read_controls(CONTROLS / "constant.sto")
    at = controls.schedule(["lmt", "lat", "rat"])
    np.testing.assert_allclose(at(-1.0), [0.0, 0.2, 0.2])
    np.testing.assert_allclose(at(5.0), [0.0, 0.2, 0.2])
    with pytest.raises(ConversionError, match=r"unknown_muscle.sto:4: column lxx"):
        read_controls(CONTROLS / "unknown_muscle.sto").schedule(["lat", "rat"])


@pytest.mark.parametrize("arguments, message", [
    ([], "give a probe FILE, or --art ART to write the .art's excitation probes as controls"),
    (["--art", str(RECORDINGS / "leftchew" / "leftchew.art"), "--step", "knots"],
     "--step knots: the excitations are sampled on one time grid; give --step S"),
    (["--art", str(RECORDINGS / "leftchew" / "leftchew.art"), "--quantity", "force"],
     "--quantity applies to a probe FILE, not to --art's excitations"),
])
def test_artisynth_probe_without_a_file_needs_art_and_takes_only_its_options(arguments, message, tmp_path, capsys):
    out = tmp_path / "controls.sto"
    assert main(["artisynth-probe", *arguments, "-o", str(out)]) == 2
    assert capsys.readouterr().err.strip() == f"jawport: error: {message}"
    assert not out.exists()


def test_artisynth_probe_art_with_a_model_writes_only_its_muscles_and_names_the_others(converted_folder, tmp_path,
                                                                                     capsys):
    out = tmp_path / "controls.sto"
    art = RECORDINGS / "leftchew" / "leftchew.art"
    assert main(["artisynth-probe", "--art", str(art), "--model", str(converted_folder), "-o", str(out)]) == 0
    assert f"left out, the model lacks them: {', '.join(JAW_ONLY_LACKS['leftchew'])}" in capsys.readouterr().out
    assert len(read_controls(out).labels) == 24


def test_artisynth_probe_art_exchanges_the_sides_and_says_when_the_art_s_folder_swapped_them(tmp_path, capsys):
    """leftchew/'s switch file swapped its .art's sides after the recording (docs/artisynth.md): the
    command says so and ``--exchange-sides`` puts each probe on the other side's muscle;
    hingeopenchew/ has no such file and no note."""
    from jawport.porting.formats.controls import read_controls

    art = RECORDINGS / "leftchew" / "leftchew.art"
    capsys.readouterr()
    assert main(["artisynth-probe", "--art", str(art), "-o", str(tmp_path / "plain.sto"), "--interpolation",
                 "pre2014"]) == 0
    printed = capsys.readouterr().out
    assert "switch says leftchew.art's left and right probes were swapped" in printed
    assert "pass --exchange-sides" in printed
    assert main(["artisynth-probe", "--art", str(art), "-o", str(tmp_path / "exchanged.sto"), "--interpolation",
                 "pre2014", "--exchange-sides"]) == 0
    printed = capsys.readouterr().out
    assert "sides exchanged" in printed and "pass --exchange-sides" not in printed
    plain, exchanged = read_controls(tmp_path / "plain.sto"), read_controls(tmp_path / "exchanged.sto")
    assert set(plain.labels) == set(exchanged.labels)
    for label in plain.labels:
        other = {"l": "r", "r": "l"}[label[0]] + label[1:]
        assert np.array_equal(exchanged.values[:, exchanged.labels.index(other)],
                              plain.values[:, plain.labels.index(label)])
    assert not np.array_equal(plain.values, exchanged.values[:, [exchanged.labels.index(n) for n in plain.labels]])
    hinge = RECORDINGS / "hingeopenchew" / CHEWING["hingeopenchew"]
    assert main(["artisynth-probe", "--art", str(hinge), "-o", str(tmp_path / "hinge.sto"), "--interpolation",
                 "pre2014"]) == 0
    assert "swapped" not in capsys.readouterr().out


@pytest.mark.parametrize("option", [["--exchange-sides"], ["--rest", "closers=0.001"]])
def test_exchange_sides_or_rest_with_a_probe_file_is_refused_in_one_line(option, tmp_path, capsys):
    capsys.readouterr()
    code = main(["artisynth-probe", str(RECORDINGS / "leftchew" / "lsm.txt"), "-o", str(tmp_path / "lsm.sto"),
                 *option])
    assert code == 2
    (message,) = capsys.readouterr().err.strip().splitlines()
    assert f"{option[0]} applies to --art's excitations" in message and not (tmp_path / "lsm.sto").exists()


def test_exchanged_sides_and_the_closers_rest_give_the_excitations_the_chewing_validation_drives(tmp_path):
    """``--exchange-sides --rest closers=0.001``: the controls equal the excitations the report's chewing
    section gives the replica (jawport.porting.artisynth.chewing.probe_excitations, sides exchanged) at
    every millisecond, to the file's printed precision."""
    from jawport.models.shipped import hannam2008_folder
    from jawport.porting.artisynth.chewing import probe_excitations
    from jawport.porting.artisynth.model import read_artisynth_model

    art = RECORDINGS / "leftchew" / "leftchew.art"
    out = tmp_path / "leftchew.sto"
    assert main(["artisynth-probe", "--art", str(art), "-o", str(out), "--interpolation", "pre2014",
                 "--exchange-sides", "--rest", "closers=0.001"]) == 0
    whole = read_artisynth_model(hannam2008_folder(), artisynth="jawlarynxdemo")
    names = [m.name for m in whole.muscles]
    at = read_controls(out).schedule(names)
    times = np.arange(0.0, 1.25, 0.001)
    validation = probe_excitations(art, whole).with_sides_exchanged().at(times)
    assert np.abs(np.array([at(t) for t in times]) - validation).max() < 1e-9


@pytest.mark.parametrize(("arguments", "message"), [
    (["--rest", "closer=0.001"], "--rest closer: no muscle named closer and no muscle group of that name"),
    (["--rest", "closers=0.001", "--rest", "lclose=0.002"], "--rest: muscle "),
])
def test_a_rest_naming_no_muscle_or_a_muscle_twice_is_refused_in_one_line(arguments, message, tmp_path, capsys):
    capsys.readouterr()
    out = tmp_path / "controls.sto"
    code = main(["artisynth-probe", "--art", str(RECORDINGS / "leftchew" / "leftchew.art"), "-o", str(out),
                 *arguments])
    assert code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert message in line and not out.exists()


def test_a_one_sided_rest_stays_on_the_muscles_it_names_when_the_sides_are_exchanged(tmp_path):
    art = RECORDINGS / "leftchew" / "leftchew.art"
    out = tmp_path / "controls.sto"
    assert main(["artisynth-probe", "--art", str(art), "-o", str(out), "--exchange-sides", "--rest", "lpt=0.3"]) == 0
    controls = read_controls(out)
    first = dict(zip(controls.labels, controls.values[0]))
    assert (first["lpt"], first["rpt"]) == (pytest.approx(0.3), 0.0)  # before any probe sets them
