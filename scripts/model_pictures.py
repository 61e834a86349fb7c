"""Pictures of the ported model for the README: the jaw at rest and at maximal gape, from the side.

    .venv/bin/python scripts/model_pictures.py CONVERSION -o docs/images/model.png

CONVERSION is a ``jawport convert`` output folder (its ``Geometry/`` meshes and ``.skel``). The
maximal gape is where the DART port's jaw is after 1 s of the opener set at full excitation
(bilateral ip, sp, ad, gh); the jaw's mesh is moved there by the port's own two-DOF map. Each view
is drawn by :mod:`jawport.report.mesh_views` from the right (OpenSim's x anterior, y up), with the
muscles as lines from origin to insertion (the model's groups: closers red, openers blue, the
others grey). The meshes are those the ``.osim`` attaches to each body.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from jawport.report.mesh_views import View

# OpenSim's axes (x anterior, y up, z right), seen from the right: the face on the right
FROM_THE_RIGHT = View("right side", right=0, up=1, depth=2, toward=-1.0)
BODY_COLOURS = {"cranium": (0.85, 0.82, 0.74), "maxilla": (0.92, 0.88, 0.78), "hyoid": (0.8, 0.8, 0.7),
                "jaw": (0.95, 0.9, 0.8)}


def read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and triangles (m, 3, 0-based) of an OBJ file as ``jawport convert`` writes it."""
    vertices, faces = [], []
    for line in Path(path).read_text().splitlines():
        if line.startswith("v "):
            vertices.append([float(v) for v in line.split()[1:4]])
        elif line.startswith("f "):
            faces.append([int(item.split("/")[0]) - 1 for item in line.split()[1:4]])
    return np.array(vertices), np.array(faces, dtype=int)


def osim_meshes(osim: Path) -> dict[str, str]:
    """Body (or ground frame) name -> the mesh file the ``.osim`` attaches to it."""
    from lxml import etree

    found = {}
    for element in etree.parse(str(osim)).iter("mesh_file"):
        owner = element.getparent().getparent().getparent()  # Mesh < attached_geometry < the body or frame
        found[owner.get("name")] = element.text.strip()
    return found


def maximal_gape_pose(folder: Path):
    """The DART port, and its TMJ coordinates after 1 s of the opener set at full excitation."""
    import jawport
    from jawport.models.excitations import THESIS_OPENERS

    port = jawport.load_dart_model(folder)
    run = jawport.simulate(folder, engine="dart", excitations=dict.fromkeys(THESIS_OPENERS, 1.0), duration_s=1.0)
    return port, float(run.coordinates["tmj_opening"][-1]), float(run.coordinates["tmj_protrusion"][-1])


def jaw_transform(port, opening_rad: float, protrusion_m: float) -> np.ndarray:
    """The jaw's 4x4 world transform at the TMJ coordinates (DART's, through the port's map)."""
    port.set_state(np.array([opening_rad, protrusion_m]), np.zeros(2))
    return port.jaw.getWorldTransform().matrix()


def _scene(meshes, transform: np.ndarray, muscles, groups: dict):
    """The meshes (the jaw's moved by ``transform``) and the muscle lines, in mm of OpenSim's axes."""
    from jawport.report.mesh_views import Scene, Surface

    def placed(body: str, vertices: np.ndarray) -> np.ndarray:
        return vertices @ transform[:3, :3].T + transform[:3, 3] if body == "jaw" else vertices

    surfaces = tuple(Surface(placed(body, vertices) * 1e3, faces, BODY_COLOURS.get(body, (0.8, 0.8, 0.8)))
                     for body, (vertices, faces) in meshes.items())
    lines, colours = [], []
    for muscle in muscles:
        jaw_point = transform[:3, :3] @ np.asarray(muscle.jaw_point_m) + transform[:3, 3]
        lines.append([np.asarray(muscle.fixed_point_m) * 1e3, jaw_point * 1e3])
        colours.append(next((colour for group, colour in groups.items() if muscle.name in group), "tab:gray"))
    return Scene(surfaces, np.array(lines), tuple(colours))


def _draw(axis, scene, title: str) -> None:
    from jawport.report.mesh_views import draw_scene

    draw_scene(axis, scene, FROM_THE_RIGHT)
    axis.set_title(title, fontsize=10)


def model_pictures_png(folder: Path) -> bytes:
    """The side views at rest and at maximal gape, as one PNG."""
    from matplotlib.figure import Figure

    from jawport.porting.conversion import read_conversion
    from jawport.porting.formats.skel import read_port_spec
    from jawport.porting.simulation import neutral_model_of

    folder = Path(folder)
    conversion = read_conversion(folder)
    meshes = {body: read_obj(folder / "Geometry" / name) for body, name in osim_meshes(conversion.osim).items()}
    port, opening, protrusion = maximal_gape_pose(folder)
    muscles = read_port_spec(conversion.skel).muscles
    model_groups = {g.name: set(g.muscles) for g in neutral_model_of(folder).groups}
    groups = {frozenset(model_groups.get("close", ())): "tab:red", frozenset(model_groups.get("open", ())): "tab:blue"}
    figure = Figure(figsize=(11, 5), dpi=90, layout="constrained")
    rest, gape = figure.subplots(1, 2)
    _draw(rest, _scene(meshes, jaw_transform(port, 0.0, 0.0), muscles, groups), "at rest (ICP)")
    _draw(gape, _scene(meshes, jaw_transform(port, opening, protrusion), muscles, groups),
          f"maximal gape (1 s of the openers): {np.degrees(opening):.1f} deg, {protrusion * 1e3:.1f} mm forward")
    figure.suptitle("The ported Hannam et al. 2008 jaw from its right (muscles: closers red, openers blue)")
    from jawport.report.plotting import figure_png

    return figure_png(figure)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args(argv)
    from jawport.ground.staging import write_bytes_atomically

    write_bytes_atomically(args.output, model_pictures_png(args.folder))
    print(f"{args.output}: the model at rest and at maximal gape (PNG)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
