"""The saloon-door TMJ: joint spec, OpenSim 4.6 and DART realisations, muscle-driven lateral movement."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import opensim
import pytest

from jawport.ground.errors import ConversionError
from jawport.joints.saloon import BlendRamp
from jawport.models import frames
from jawport.porting.engines.opensim import simulate_constant_excitations  # noqa: E402
from jawport.porting.engines.opensim_functions import check_spline_errors  # noqa: E402
from jawport.porting.formats.opensim import opensim_document  # noqa: E402
from jawport.porting.formats.opensim_saloon import refuse_coupler_functions  # noqa: E402
from jawport.porting.ported.tmj import saloon_tmj_of

VARIANTS = ("saloon", "saloon-path")
RIGHT_PTERYGOID = {"rip": 1.0, "rsp": 1.0}
LEFT_PTERYGOID = {"lip": 1.0, "lsp": 1.0}
OPENING = {"lad": 1.0, "rad": 1.0}
PROTRUSION = {"lip": 1.0, "rip": 1.0, "lsp": 1.0, "rsp": 1.0}
DURATION_S = 0.5
M_TO_MM = 1e3


@pytest.fixture(scope="module")
def ported(thesis_port):
    """The ported model ``jawport convert`` writes by default."""
    return thesis_port


def with_tmj(ported, tmj):
    return dataclasses.replace(ported, tmj=tmj)


@pytest.fixture(scope="module")
def osim_files(ported, model, tmp_path_factory):
    folder = tmp_path_factory.mktemp("saloon")
    files = {"two-dof": folder / "two_dof.osim"}
    # The two-DOF joint the saloon door holds behind its pins (its default laws, no teeth): the port's
    # own joint has jawmodel's teeth and stiff posterior stop, which hold the digastrics' opening 1.04 mm
    # from the saloon door's path (the condyles retrude onto the stop).
    files["two-dof"].write_bytes(opensim_document(with_tmj(ported, saloon_tmj_of(model, "saloon").two_dof)))
    for variant in VARIANTS:
        files[variant] = folder / f"{variant}.osim"
        files[variant].write_bytes(opensim_document(with_tmj(ported, saloon_tmj_of(model, variant))))
    return files


@pytest.fixture(scope="module")
def runs(osim_files):
    """OpenSim forward runs, computed once each on first use: runs(model_key, excitation_name)."""
    cache = {}
    drives = {"right": RIGHT_PTERYGOID, "left": LEFT_PTERYGOID, "opening": OPENING, "protrusion": PROTRUSION}

    def run(key: str, drive: str):
        if (key, drive) not in cache:
            cache[key, drive] = simulate_constant_excitations(osim_files[key], drives[drive], DURATION_S)
        return cache[key, drive]
    return run


def incisor_mm(run) -> np.ndarray:
    return run.marker_displacement_m("lowerincisor") * M_TO_MM


def test_blend_ramp_is_zero_then_linear_outside_the_band_and_c2_inside():
    ramp = BlendRamp(0.01)
    outside = np.array([-0.2, -0.0051, 0.0051, 0.2])
    assert np.array_equal(ramp.value(outside[:2]), [0.0, 0.0])
    assert np.array_equal(ramp.value(outside[2:]), outside[2:])
    edges = np.array([-0.005, 0.005])
    for function, expected in ((ramp.value, [0.0, 0.005]), (ramp.first, [0.0, 1.0]), (ramp.second, [0.0, 0.0])):
        assert function(edges - 1e-12) == pytest.approx(expected, abs=1e-6)
        assert function(edges + 1e-12) == pytest.approx(expected, abs=1e-6)
    assert ramp.value(0.0) == pytest.approx(ramp.leak_rad) == pytest.approx(3 * 0.01 / 32)
    x = np.linspace(-0.006, 0.006, 12001)
    assert np.max(np.abs(np.gradient(ramp.value(x), x) - ramp.first(x))) < 1e-6
    assert np.max(np.abs(np.gradient(ramp.first(x), x) - ramp.second(x))) < 0.2


@pytest.mark.parametrize("variant", VARIANTS)
def test_simm_splines_match_the_exact_functions_below_1e_6_rad(model, variant):
    saloon = saloon_tmj_of(model, variant)
    errors = check_spline_errors(saloon)
    assert len(errors) == (2 if variant == "saloon" else 4)
    assert max(e.value_rad for e in errors) < 1e-6
    peak_curvature = float(saloon.ramp.second(0.0))
    assert max(e.second for e in errors if e.name.endswith("_coupling")) < 1e-3 * peak_curvature


def test_a_coupler_with_a_piecewise_linear_function_is_refused(ported, model):
    from lxml import etree

    document = opensim_document(with_tmj(ported, saloon_tmj_of(model, "saloon")))
    root = etree.fromstring(document)
    root.find(".//CoordinateCouplerConstraint/coupled_coordinates_function/SimmSpline").tag = "PiecewiseLinearFunction"
    bad = etree.tostring(root, pretty_print=True)
    refuse_coupler_functions(document, "good.osim")
    with pytest.raises(ConversionError, match=r"bad\.osim:\d+: .*PiecewiseLinearFunction.*second derivatives"):
        refuse_coupler_functions(bad, "bad.osim")


def _canonical(element) -> bytes:
    from lxml import etree

    return etree.tostring(element, method="c14n")


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_saloon_doors_document_is_the_two_dof_one_with_the_doors_elements_around_its_joint(ported, model,
                                                                                                 variant):
    """Written in one pass: every element of the two-DOF TMJ's document is in the saloon door's, the
    same as canonical XML, but the two-DOF joint's parent frame, which hangs from the last phantom
    body; the door adds its phantom bodies, its pins in front of the two-DOF joint, its couplers and
    its lateral law."""
    from lxml import etree

    saloon = saloon_tmj_of(model, variant)
    parser = etree.XMLParser(remove_blank_text=True)
    plain = etree.fromstring(opensim_document(with_tmj(ported, saloon.two_dof)), parser).find("Model")
    door = etree.fromstring(opensim_document(with_tmj(ported, saloon)), parser).find("Model")
    added, sets = {}, ("BodySet", "JointSet", "ForceSet", "MarkerSet")
    for container in sets:
        mine = {e.get("name"): e for e in door.find(f"{container}/objects")}
        theirs = {e.get("name"): e for e in plain.find(f"{container}/objects")}
        added[container] = [name for name in mine if name not in theirs]
        joint = theirs.pop("tmj", None)
        if joint is not None:
            parent = joint.find("frames/PhysicalOffsetFrame[@name='ground_offset']/socket_parent")
            parent.text = "/bodyset/tmj_phantom_2"
            assert _canonical(mine["tmj"]) == _canonical(joint)
        assert all(_canonical(mine[name]) == _canonical(element) for name, element in theirs.items()), container
    assert added == {"BodySet": ["tmj_phantom_1", "tmj_phantom_2", "tmj_lateral_phantom"],
                     "JointSet": ["tmj_lateral", "tmj_pin_left", "tmj_pin_right"],
                     "ForceSet": ["tmj_lateral_law"], "MarkerSet": []}
    assert [e.get("name") for e in door.find("JointSet/objects")][-1] == "tmj"
    assert [e.get("name") for e in door.find("ConstraintSet/objects")] == ["tmj_pin_left_coupler",
                                                                           "tmj_pin_right_coupler"]
    assert plain.find("ConstraintSet") is None
    others = {e.tag for e in plain if e.tag not in sets}  # credits, units, gravity, ground, ...
    assert [_canonical(e) for e in plain if e.tag in others] == [_canonical(e) for e in door if e.tag in others]


@pytest.mark.parametrize("width, message", [(0.0, "blend width must be > 0"), (-0.01, "blend width must be > 0"),
                                            (0.5, "wider than the lateral coordinate range")])
def test_bad_blend_width_gives_a_conversion_error(model, width, message):
    with pytest.raises(ConversionError, match=message):
        saloon_tmj_of(model, "saloon", blend_width_rad=width)


def test_every_bad_parameter_is_listed_in_one_conversion_error(model):
    from jawport.joints.two_dof import CubicPath

    with pytest.raises(ConversionError) as error:
        saloon_tmj_of(model, "hinge", blend_width_rad=float("nan"), path=CubicPath(length_mm=0.0),
                       pin_axis=(1.0, 0.0, 0.0), lateral_range_rad=(0.1, 0.2))
    message = str(error.value)
    for part in ("'hinge' is not one of saloon, saloon-path", "must contain 0", "blend width must be > 0",
                 "90.0 degrees from vertical", "path length must be > 0 mm"):
        assert part in message


def test_zero_length_pin_axis_gives_a_conversion_error(model):
    with pytest.raises(ConversionError, match=r"pin axis \(0\.0, 0\.0, 0\.0\) has zero length"):
        saloon_tmj_of(model, "saloon-path", pin_axis=(0.0, 0.0, 0.0))


@pytest.mark.parametrize("variant", VARIANTS)
def test_opensim_model_places_the_jaw_as_the_joint_spec(model, osim_files, variant):
    saloon = saloon_tmj_of(model, variant)
    osim = opensim.Model(str(osim_files[variant]))
    state = osim.initSystem()
    names = ("lowerincisor", "ltmj", "rtmj")
    source = [model.marker(n).position_mm for n in names]
    worst = 0.0
    for opening, protrusion_mm, phi in ((0.3, 5.0, 0.05), (0.1, 2.0, -0.004), (0.0, 0.0, -0.12)):
        values = {"tmj_opening": opening, "tmj_protrusion": protrusion_mm / M_TO_MM, "tmj_lateral": phi,
                  "tmj_pin_left": saloon.pin_angles(phi)[0], "tmj_pin_right": saloon.pin_angles(phi)[1]}
        for name, value in values.items():
            osim.getCoordinateSet().get(name).setValue(state, value, False)
        osim.realizePosition(state)
        got = np.array([osim.getMarkerSet().get(n).getLocationInGround(state).to_numpy() for n in names])
        expected = frames.point_to_si(saloon.move_points(source, opening, protrusion_mm, phi))
        worst = max(worst, float(np.max(np.abs(got - expected))))
    assert worst < (1e-12 if variant == "saloon" else 1e-9)


# Largest horizontal travel (mm) of the left condyle under full rip + rsp, as measured: it slides
# forward with the protrusion coordinate, then returns (saloon 1.03 mm at 0.115 s, 0.41 mm at
# 0.5 s; saloon-path 7.15 mm at 0.275 s, 3.9 mm at 0.5 s: the path tilt rolls the jaw about the
# left condyle, which the jaw damping resists, so protrusion leads). The ArtiSynth replica slides
# too (7.2 mm at 0.15 s, 0.86 mm at 0.5 s).
WORKING_CONDYLE_SLIDE_MM = {"saloon": 1.03, "saloon-path": 7.15}


@pytest.mark.parametrize("variant", VARIANTS)
def test_right_lateral_pterygoid_moves_the_incisor_left_by_5_mm(runs, variant):
    assert incisor_mm(runs(variant, "right"))[-1, 2] <= -5.0


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_left_condyle_slides_while_the_jaw_turns_about_it_by_todays_figures(runs, variant):
    """A known shortfall (README): the goal was < 1 mm of horizontal travel of the left condyle."""
    left_condyle = runs(variant, "right").marker_displacement_m("ltmj") * M_TO_MM
    slide = float(np.max(np.hypot(left_condyle[:, 0], left_condyle[:, 2])))
    print(f"{variant}: left condyle moves at most {slide:.3f} mm")
    assert slide == pytest.approx(WORKING_CONDYLE_SLIDE_MM[variant], abs=0.05)


@pytest.mark.parametrize("variant", VARIANTS)
def test_left_lateral_pterygoid_mirrors_the_movement_within_0_1_mm(runs, variant):
    right, left = incisor_mm(runs(variant, "right")), incisor_mm(runs(variant, "left"))
    assert left[-1, 2] >= 5.0
    assert abs(left[-1, 2] + right[-1, 2]) < 0.1


@pytest.mark.parametrize("variant", VARIANTS)
def test_at_most_one_pin_opens_past_the_leak_and_couplers_hold_below_1e_6_rad(runs, model, variant):
    saloon = saloon_tmj_of(model, variant)
    for drive in ("right", "left"):
        coordinates = runs(variant, drive).coordinates
        phi, left, right = (coordinates[n] for n in ("tmj_lateral", "tmj_pin_left", "tmj_pin_right"))
        open_pins = (np.abs(left) > saloon.ramp.leak_rad).astype(int) + (np.abs(right) > saloon.ramp.leak_rad)
        assert np.all(open_pins <= 1)
        assert np.max(np.abs(left - saloon.left.coupling.value(phi))) < 1e-6
        assert np.max(np.abs(right - saloon.right.coupling.value(phi))) < 1e-6


def test_a_symmetric_protrusion_breaks_symmetry_with_pins_that_translate_forward(runs):
    """A known shortfall (README): with pins that translate strictly forward, a bilateral forward
    pull balanced by the articular path makes lateral = 0 unstable: the drift grows from rounding
    error (measured 3.6 mm, lateral 0.043 rad); saloon-path stays symmetric (7.8e-6 mm).
    See joints/saloon.py, Stability."""
    saloon, two_dof = runs("saloon", "protrusion"), runs("two-dof", "protrusion")
    drift = float(np.max(np.linalg.norm(saloon.markers_m["lowerincisor"] - two_dof.markers_m["lowerincisor"],
                                        axis=1)) * M_TO_MM)
    print(f"saloon protrusion: incisor drifts {drift:.3f} mm from the two-DOF path")
    assert drift == pytest.approx(3.6, abs=0.5)


@pytest.mark.parametrize("variant, drive", [
    ("saloon", "opening"), ("saloon-path", "opening"), ("saloon-path", "protrusion")])
def test_without_lateral_force_the_saloon_door_moves_as_the_two_dof_joint(runs, variant, drive):
    saloon, two_dof = runs(variant, drive), runs("two-dof", drive)
    assert np.max(np.abs(incisor_mm(two_dof))) > 5.0
    difference = (saloon.markers_m["lowerincisor"] - two_dof.markers_m["lowerincisor"]) * M_TO_MM
    print(f"{variant} {drive}: incisor path differs by at most {np.max(np.linalg.norm(difference, axis=1)):.3g} mm")
    assert np.max(np.linalg.norm(difference, axis=1)) < 0.2


@pytest.fixture(scope="module")
def converted(ported, model, tmp_path_factory):
    from jawport.porting.conversion import convert

    return {variant: convert(with_tmj(ported, saloon_tmj_of(model, variant)), model.sources[0].path.parent,
                             tmp_path_factory.mktemp(variant)) for variant in VARIANTS}


@pytest.mark.parametrize("variant", VARIANTS)
def test_conversion_writes_both_engines_models_and_records_the_approximation(converted, variant):
    outputs = converted[variant]
    osim = opensim.Model(str(outputs.osim))
    osim.initSystem()
    names = {osim.getCoordinateSet().get(k).getName() for k in range(osim.getCoordinateSet().getSize())}
    assert {"tmj_opening", "tmj_protrusion", "tmj_lateral", "tmj_pin_left", "tmj_pin_right"} <= names
    assert osim.getConstraintSet().getSize() == 2
    assert outputs.manifest["tmj"]["kind"] == variant
    entry = outputs.manifest["tmj"]["saloon_door"]
    assert 0 < entry["approximation"]["opensim_simmspline_max_error_rad"] < 1e-6
    assert entry["blend_leak_rad"] == pytest.approx(3 * entry["blend_width_rad"] / 32)


@pytest.mark.parametrize("variant", VARIANTS)
def test_dart_saloon_door_follows_opensim_within_0_5_mm_rmse(runs, converted, variant):
    from jawport.porting.engines.dart_saloon import (
        DartSaloon,
        coupling_error_rad,
        kinematic_error_m,
        simulate_dart_saloon,
    )

    dart_model = DartSaloon.from_skel(converted[variant].skel)
    assert dart_model.saloon.variant == variant
    assert kinematic_error_m(dart_model, [(0.3, 5.0, 0.05), (0.0, 0.0, -0.12)]) < 1e-12
    assert coupling_error_rad(dart_model, np.linspace(-0.2, 0.2, 81)) == 0.0
    dart_run = simulate_dart_saloon(dart_model, RIGHT_PTERYGOID, DURATION_S, step_s=2.5e-4)
    opensim_run = runs(variant, "right")
    assert np.array_equal(dart_run.times_s.round(9), opensim_run.times_s.round(9))
    difference = (dart_run.markers_m["lowerincisor"] - opensim_run.markers_m["lowerincisor"]) * M_TO_MM
    assert math.sqrt(np.mean(np.sum(difference**2, axis=1))) < 0.5
    assert incisor_mm(dart_run)[-1, 2] <= -5.0


def test_convert_command_writes_the_saloon_door_models_and_records_the_tmj(tmp_path):
    import json

    from jawport.cli import main
    from jawport.porting.engines.dart_saloon import DartSaloon

    output = tmp_path / "out"
    assert main(["convert", "-o", str(output), "--tmj", "saloon"]) == 0
    document = json.loads((output / "manifest.json").read_text())
    assert document["tmj"]["kind"] == "saloon" and document["options"]["tmj"] == "saloon"
    assert document["tmj"]["saloon_door"]["approximation"]["opensim_simmspline_max_error_rad"] < 1e-6
    osim = opensim.Model(str(output / "hannam2008.osim"))
    osim.initSystem()
    assert osim.getCoordinateSet().contains("tmj_lateral")
    assert DartSaloon.from_skel(output / "hannam2008.skel").saloon.variant == "saloon"
    written = {entry["path"] for entry in document["outputs"]}
    assert {"hannam2008.osim", "hannam2008.skel"} <= written
