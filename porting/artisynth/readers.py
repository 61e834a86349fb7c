"""Readers for the ArtiSynth dynjaw input files, one function per format.

Each returns plain records carrying the line they came from, so that later checks (an unknown
body, a duplicate muscle) can point at the offending line. Landmarks are returned in mm.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from jawport.ground.errors import ConversionError
from jawport.ground.text_lines import SourceLine, parse_float, read_lines, source_lines
from jawport.models.types import Mesh, Vec3

CM_TO_MM = 10.0


@dataclass(frozen=True)
class MuscleInfoRow:
    abbrev: str
    origin_body: str
    insertion_body: str
    paired: bool
    full_name: str
    line: SourceLine


@dataclass(frozen=True)
class GroupRow:
    abbrev: str
    full_name: str
    members: tuple[str, ...]
    line: SourceLine


@dataclass(frozen=True)
class BodyRow:
    name: str
    mesh_file: str
    line: SourceLine


@dataclass(frozen=True)
class TableRow:
    """One data row of a CSV table: values by column name and the row's line."""

    values: dict[str, str]
    line: SourceLine


def read_muscle_info(path: Path) -> list[MuscleInfoRow]:
    """``muscleInfo.txt``: abbreviation, origin body, insertion body, paired|single, "name"."""
    rows = []
    for line in source_lines(path):
        if len(line.fields) != 5:
            raise line.error(
                "expected 5 fields (abbrev origin insertion paired|single \"name\"), "
                f"found {len(line.fields)}"
            )
        abbrev, origin, insertion, pairing, name = line.fields
        if pairing not in ("paired", "single"):
            raise line.error(f"expected 'paired' or 'single', found {pairing!r}")
        rows.append(MuscleInfoRow(abbrev, origin, insertion, pairing == "paired", name, line))
    return rows


def read_name_list(path: Path) -> list[SourceLine]:
    """``muscleList.txt`` and its kind: one name a line, ``#`` comments a line out."""
    lines = source_lines(path)
    for line in lines:
        if len(line.fields) != 1:
            raise line.error(f"expected one name, found {len(line.fields)} fields")
    return lines


def read_muscle_groups(path: Path) -> list[GroupRow]:
    """``muscleGroupsInfo.txt``: abbreviation, "name", then members (muscles or groups)."""
    rows = []
    for line in source_lines(path):
        if len(line.fields) < 3:
            raise line.error("expected a group abbreviation, a quoted name and members")
        rows.append(GroupRow(line.fields[0], line.fields[1], line.fields[2:], line))
    return rows


def read_body_list(path: Path) -> list[BodyRow]:
    """``bodyList.txt``: body name and its mesh file name."""
    rows: list[BodyRow] = []
    for line in source_lines(path):
        if len(line.fields) != 2:
            raise line.error(f"expected a body name and a mesh file, found {len(line.fields)} fields")
        earlier = next((row for row in rows if row.name == line.fields[0]), None)
        if earlier is not None:
            raise line.error(f"body {line.fields[0]!r} is listed again (first at line {earlier.line.number})")
        rows.append(BodyRow(line.fields[0], line.fields[1], line))
    return rows


@dataclass(frozen=True)
class LandmarkFile:
    """The points of an Amira landmark file (mm) with the line of each and of ``define Markers``."""

    path: Path
    points: tuple[Vec3, ...]
    lines: tuple[int, ...]
    define_line: int


# The largest landmark coordinate (mm) a model may hold: 1000 km, far past any mesh and far below
# where squares of lengths overflow.
MAX_COORDINATE_MM = 1e9


def read_landmarks(path: Path, expected_points: int | None = None) -> list[Vec3]:
    """An Amira ASCII landmark file; coordinates are converted from cm to mm.

    With ``expected_points`` a file declaring (and holding) another number of points is
    refused at its ``define Markers`` line.
    """
    return list(read_landmark_file(path, expected_points).points)


def read_landmark_file(path: Path, expected_points: int | None = None) -> LandmarkFile:
    """:func:`read_landmarks` with the line of every point."""
    path = Path(path)
    lines = read_lines(path)
    if not lines or not lines[0].startswith("# AmiraMesh") or "ASCII" not in lines[0]:
        raise ConversionError("expected an '# AmiraMesh 3D ASCII' header", path, 1)
    declared, define_line = _declared_marker_count(path, lines)
    start = _data_section_start(path, lines, define_line)
    points, numbers = [], []
    for number in range(start + 1, len(lines) + 1):
        text = lines[number - 1].strip()
        if not text or text.startswith("#"):
            continue
        if text.startswith("@"):
            break
        line = SourceLine(path, number, tuple(text.split()))
        if len(line.fields) != 3:
            raise line.error(f"expected 3 coordinates, found {len(line.fields)}")
        x, y, z = (parse_float(f, line, "a coordinate in cm") * CM_TO_MM for f in line.fields)
        if not all(abs(v) <= MAX_COORDINATE_MM for v in (x, y, z)):  # nan and inf too
            raise line.error(f"expected coordinates of at most {MAX_COORDINATE_MM:g} mm in magnitude once converted "
                             "from cm (beyond it no muscle length or moment arm is a finite number)")
        points.append((x, y, z))
        numbers.append(number)
    if len(points) != declared:
        raise ConversionError(
            f"'define Markers {declared}' but the data section holds {len(points)} points",
            path,
            define_line,
        )
    if expected_points is not None and declared != expected_points:
        raise ConversionError(
            f"expected {expected_points} points, found 'define Markers {declared}'", path, define_line
        )
    return LandmarkFile(path, tuple(points), tuple(numbers), define_line)


def _declared_marker_count(path: Path, lines: list[str]) -> tuple[int, int]:
    for number, raw in enumerate(lines, start=1):
        fields = raw.split()
        if fields[:2] == ["define", "Markers"]:
            if len(fields) != 3 or not fields[2].isdigit() or not fields[2].isascii():
                raise ConversionError("expected 'define Markers N' with a whole number N", path, number)
            return int(fields[2]), number
    raise ConversionError("missing 'define Markers N' (the header ends here)", path, len(lines))


def _data_section_start(path: Path, lines: list[str], define_line: int) -> int:
    for number, raw in enumerate(lines, start=1):
        if raw.strip() == "@1":
            return number
    raise ConversionError("missing the data section marker '@1' after 'define Markers'", path, define_line)


def read_obj(path: Path) -> Mesh:
    """A Wavefront OBJ mesh (vertices and faces; polygons are fanned into triangles)."""
    path = Path(path)
    vertices: list[Vec3] = []
    faces: list[tuple[int, int, int]] = []
    lines = read_lines(path)
    for number, raw in enumerate(lines, start=1):
        fields = raw.split()
        if not fields:
            continue
        if fields[0] == "v":
            vertices.append(_plain_vertex(fields) or _vertex(SourceLine(path, number, tuple(fields))))
        elif fields[0] == "f":
            faces.extend(_plain_triangles(fields, len(vertices))
                         or _triangles(SourceLine(path, number, tuple(fields)), len(vertices)))
    if not vertices or not faces:
        raise ConversionError(f"expected vertices ('v x y z') and faces ('f i j k'), found {len(vertices)} "
                              f"vertices and {len(faces)} faces by the end of the file", path, max(len(lines), 1))
    return Mesh(path, tuple(vertices), tuple(faces))


# A mesh has hundreds of thousands of lines: each line is first read the quick way, which takes
# the common spelling only (a vertex of three finite numbers, a face of positive in-range indices)
# and gives None for anything else; that line is then read again by the careful reader, which
# takes every other valid spelling and names the line of a bad one.

def _plain_vertex(fields: list[str]) -> Vec3 | None:
    if len(fields) < 4:
        return None
    try:
        x, y, z = float(fields[1]), float(fields[2]), float(fields[3])
    except ValueError:
        return None
    return (x, y, z) if math.isfinite(x + y + z) else None


def _vertex(line: SourceLine) -> Vec3:
    if len(line.fields) < 4:
        raise line.error("expected 'v x y z'")
    x, y, z = (parse_float(f, line, "a vertex coordinate") for f in line.fields[1:4])
    return (x, y, z)


def _plain_triangles(fields: list[str], vertex_count: int) -> list[tuple[int, int, int]] | None:
    if len(fields) < 4:
        return None
    try:
        indices = [int(field) - 1 for field in fields[1:]]
    except ValueError:
        return None
    if not all(0 <= index < vertex_count for index in indices):
        return None
    return [(indices[0], indices[k], indices[k + 1]) for k in range(1, len(indices) - 1)]


def _triangles(line: SourceLine, vertex_count: int) -> list[tuple[int, int, int]]:
    indices = []
    for field in line.fields[1:]:
        head = field.split("/")[0]
        try:
            index = int(head)
        except ValueError:
            raise line.error(f"expected a vertex index, found {field!r}") from None
        index = index - 1 if index > 0 else vertex_count + index
        if not 0 <= index < vertex_count:
            raise line.error(f"vertex index {head} is out of range (1..{vertex_count})")
        indices.append(index)
    if len(indices) < 3:
        raise line.error("expected a face with at least 3 vertices")
    return [(indices[0], indices[k], indices[k + 1]) for k in range(1, len(indices) - 1)]


def read_csv_table(path: Path, required: tuple[str, ...]) -> list[TableRow]:
    """A CSV table with ``#`` comment lines; the header must hold every required column once."""
    path = Path(path)
    lines = read_lines(path)
    numbered = [(number, raw) for number, raw in enumerate(lines, start=1)
                if raw.strip() and not raw.lstrip().startswith("#")]
    if not numbered:
        raise ConversionError("expected a header row, found no data", path, max(len(lines), 1))
    header_number, header_text = numbered[0]
    header = _csv_cells(path, header_number, header_text)
    missing = [name for name in required if name not in header]
    if missing:
        raise ConversionError(
            f"missing column(s) {', '.join(missing)}; the header has {', '.join(header)}",
            path,
            header_number,
        )
    repeated = sorted({name for name in header if header.count(name) > 1 and name in required})
    if repeated:
        raise ConversionError(f"column(s) {', '.join(repeated)} appear more than once", path, header_number)
    rows = []
    for number, text in numbered[1:]:
        cells = _csv_cells(path, number, text)
        line = SourceLine(path, number, tuple(cells))
        if len(cells) != len(header):
            raise line.error(f"expected {len(header)} columns, found {len(cells)}")
        rows.append(TableRow(dict(zip(header, cells)), line))
    return rows


def _csv_cells(path: Path, number: int, text: str) -> list[str]:
    try:
        return [cell.strip() for cell in next(csv.reader([text], strict=True))]
    except csv.Error as error:
        raise ConversionError(f"cannot split the line into CSV cells ({error})", path, number) from None
