"""Mutations of valid input files for the readers' property-based tests (hypothesis).

:func:`mutated` draws one of the seed files and applies one to four mutations, each drawn from

- byte mutations: replace, insert (random or special bytes: invalid UTF-8, NUL, CR, ...),
  delete or duplicate a run, truncate;
- token mutations: a field (text between white space and punctuation) replaced by an
  interesting token (``nan``, ``-0``, ``1e309``, a quote, a keyword of the format ...), deleted,
  duplicated or swapped with another; a number scaled, negated or made huge;
- line mutations: a line deleted, duplicated, swapped with another or an interesting line added;
- with ``xml=True`` also element mutations through lxml: an element removed or duplicated,
  an attribute or a text set to an interesting token or removed, a tag renamed.

The mutations are hypothesis draws, so a failing file shrinks to a small change of a seed.
"""

from __future__ import annotations

import re

from hypothesis import strategies as st

TOKENS = (
    "", "0", "-0", "1", "-1", "2", "3", "0.5", "1e308", "1e309", "-1e309", "1e-320", "nan", "NaN", "inf", "-inf",
    "Infinity", "0x10", "1_000", "\u0669", "99999999999999999999999", "9" * 400, "#", "@1", "@2", "@", '"', "'",
    "\\", ",", ",,", ";", "=", " ", "\t", "define", "Markers", "define Markers 2", "paired", "single", "jaw", "cranium",
    "maxilla", "hyoid", "at", "lat", "v", "f", "vn", "vt", "f 1 2", "f 0 0 0", "-2147483648", "abbrev", "max_force",
    "opt_length", "pennation_deg", "endheader", "time", "nRows=1", "<", ">", "&", "</", "/>", "&amp;", "&#0;",
    "&lt;", "<!--", "]]>", "\u00e9", "\u2028", "\x0c", "\r", "\x85", "\ufeff", "true", "false", "yes", "none",
    "/ground", "..", "/bodyset/nowhere", "tmj_opening",
)
SPECIAL_BYTES = (b"\xff", b"\xfe", b"\x00", b"\r", b"\n", b"\r\n", b"\xc3", b"\xe2\x80\xa8", b"\xef\xbb\xbf",
                 b"\x80", b"\t", b" ", b"\"", b"#", b"\xf0\x9f\x98")
INTERESTING_LINES = ("", "#", "# comment", "@1", "define Markers 0", "define Markers 3", "f 1 2 3", "v 1 2 3",
                     "v nan 0 0", "f -1 -2 -3", "f 1/1/1 2/2/2", "abbrev,max_force", ",,,,,,", '"unclosed',
                     "at cranium jaw paired", "jaw jaw_smooth.obj", "endheader", "time\tx", "1 2 3 4",
                     "<x>1</x>", "</skel>")
SEPARATORS = re.compile(r"(\s+|[,\"'<>=/{}()\[\]@#;])")
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _text(data: bytes) -> str:
    return data.decode("utf-8", "surrogateescape")


def _bytes(text: str) -> bytes:
    return text.encode("utf-8", "surrogateescape")


def _position(draw, data, extra: int = 0) -> int:
    return draw(st.integers(0, max(len(data) - 1 + extra, 0)))


def replace_byte(draw, data: bytes) -> bytes:
    if not data:
        return bytes([draw(st.integers(0, 255))])
    i = _position(draw, data)
    return data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1:]


def insert_bytes(draw, data: bytes) -> bytes:
    i = _position(draw, data, 1)
    chunk = draw(st.sampled_from(SPECIAL_BYTES) | st.binary(min_size=1, max_size=8))
    return data[:i] + chunk + data[i:]


def delete_run(draw, data: bytes) -> bytes:
    i = _position(draw, data)
    return data[:i] + data[i + draw(st.integers(1, 64)):]


def duplicate_run(draw, data: bytes) -> bytes:
    i = _position(draw, data)
    run = data[i:i + draw(st.integers(1, 256))]
    j = _position(draw, data, 1)
    return data[:j] + run + data[j:]


def truncate(draw, data: bytes) -> bytes:
    return data[:_position(draw, data, 1)]


def _token_indices(parts: list[str]) -> list[int]:
    return [k for k, part in enumerate(parts) if part and not SEPARATORS.fullmatch(part)]


def _with_token(draw, data: bytes, change) -> bytes:
    parts = SEPARATORS.split(_text(data))
    indices = _token_indices(parts)
    if not indices:
        return data
    k = draw(st.sampled_from(indices))
    change(draw, parts, k, indices)
    return _bytes("".join(parts))


def _replace_token(draw, parts, k, indices):
    parts[k] = draw(st.sampled_from(TOKENS) | st.text(max_size=8))


def _delete_token(draw, parts, k, indices):
    parts[k] = ""


def _duplicate_token(draw, parts, k, indices):
    parts[k] = parts[k] + draw(st.sampled_from((" ", ",", "\t", ""))) + parts[k]


def _swap_tokens(draw, parts, k, indices):
    j = draw(st.sampled_from(indices))
    parts[k], parts[j] = parts[j], parts[k]


def _perturb_number(draw, parts, k, indices):
    numbers = [j for j in indices if NUMBER.fullmatch(parts[j])]
    if not numbers:
        return
    j = draw(st.sampled_from(numbers))
    value = float(parts[j])
    parts[j] = draw(st.sampled_from((repr(-value), repr(value * 1e6), repr(value * 1e-6), "-0", "0", "1e309", "nan",
                                     repr(value + 1), str(int(value) if abs(value) < 1e15 else 0) + "000000")))


def replace_token(draw, data):
    return _with_token(draw, data, _replace_token)


def delete_token(draw, data):
    return _with_token(draw, data, _delete_token)


def duplicate_token(draw, data):
    return _with_token(draw, data, _duplicate_token)


def swap_tokens(draw, data):
    return _with_token(draw, data, _swap_tokens)


def perturb_number(draw, data):
    return _with_token(draw, data, _perturb_number)


def _lines(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def delete_line(draw, data):
    lines = _lines(data)
    del lines[draw(st.integers(0, len(lines) - 1))]
    return b"\n".join(lines)


def duplicate_line(draw, data):
    lines = _lines(data)
    k = draw(st.integers(0, len(lines) - 1))
    lines.insert(draw(st.integers(0, len(lines))), lines[k])
    return b"\n".join(lines)


def swap_lines(draw, data):
    lines = _lines(data)
    i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
    lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def insert_line(draw, data):
    lines = _lines(data)
    lines.insert(draw(st.integers(0, len(lines))), _bytes(draw(st.sampled_from(INTERESTING_LINES))))
    return b"\n".join(lines)


def _with_element(draw, data: bytes, change) -> bytes:
    from lxml import etree

    try:
        root = etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))
    except (etree.XMLSyntaxError, ValueError):
        return data
    elements = [e for e in root.iter() if isinstance(e.tag, str)]
    element = elements[draw(st.integers(0, len(elements) - 1))]
    change(draw, element, root)
    return etree.tostring(root.getroottree(), xml_declaration=True, encoding="UTF-8")


def _remove_element(draw, element, root):
    if element is not root:
        element.getparent().remove(element)


def _duplicate_element(draw, element, root):
    from copy import deepcopy

    if element is not root:
        element.addnext(deepcopy(element))


def _xml_safe(text: str) -> str:
    return "".join(c for c in text if c in "\t\n\r" or (" " <= c <= "\ud7ff") or ("\ue000" <= c <= "\ufffd"))


def _set_attribute(draw, element, root):
    names = list(element.attrib) or ["name"]
    element.set(draw(st.sampled_from(names)), _xml_safe(draw(st.sampled_from(TOKENS) | st.text(max_size=8))))


def _delete_attribute(draw, element, root):
    if element.attrib:
        del element.attrib[draw(st.sampled_from(list(element.attrib)))]


def _set_text(draw, element, root):
    element.text = _xml_safe(draw(st.sampled_from(TOKENS) | st.text(max_size=8)))


def _rename_tag(draw, element, root):
    element.tag = draw(st.sampled_from(("body", "joint", "muscle", "millard", "tmj", "path", "x", "Body",
                                        "Coordinate", "Marker", "unknown", "socket_parent_frame")))


def remove_element(draw, data):
    return _with_element(draw, data, _remove_element)


def duplicate_element(draw, data):
    return _with_element(draw, data, _duplicate_element)


def set_attribute(draw, data):
    return _with_element(draw, data, _set_attribute)


def delete_attribute(draw, data):
    return _with_element(draw, data, _delete_attribute)


def set_text(draw, data):
    return _with_element(draw, data, _set_text)


def rename_tag(draw, data):
    return _with_element(draw, data, _rename_tag)


BYTE_MUTATIONS = (replace_byte, insert_bytes, delete_run, duplicate_run, truncate)
TOKEN_MUTATIONS = (replace_token, delete_token, duplicate_token, swap_tokens, perturb_number,
                   delete_line, duplicate_line, swap_lines, insert_line)
XML_MUTATIONS = (remove_element, duplicate_element, set_attribute, delete_attribute, set_text, rename_tag)


@st.composite
def mutated(draw, seeds: tuple[bytes, ...], xml: bool = False) -> bytes:
    """One seed with one to four mutations (element mutations too when ``xml``)."""
    data = draw(st.sampled_from(seeds))
    kinds = BYTE_MUTATIONS + TOKEN_MUTATIONS + (XML_MUTATIONS * 2 if xml else ())
    for _ in range(draw(st.integers(1, 4))):
        data = draw(st.sampled_from(kinds))(draw, data)
    return data
