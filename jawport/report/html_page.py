"""The self-contained ``index.html``: inline CSS, tables, plots as embedded base64 PNG.

The page reads top down: what the report is (and whether it is a quick one), the summary of
validation figures against their goals, the contents with one sentence per section, the
sections (each opening with what it shows), the glossary of labels and muscle
abbreviations, and last what could not be computed and why. Numbers are shown by
:func:`jawport.report.tables.cell_text` (at most four significant digits, never ``-0``).
"""

from __future__ import annotations

from html import escape

from jawport.report.jsonable import missing_entries
from jawport.report.tables import cell_text, number_text

STYLE = """
body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.85em}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:right;vertical-align:top}
th{background:#eee}td:first-child,th:first-child{text-align:left}
td.text{text-align:left}#validation-goals th{text-align:left}
caption{font-weight:bold;text-align:left;padding:4px 0}
.what{font-style:italic;color:#333}.timing{color:#777;font-size:0.85em}
.notice{background:#fff6d6;border:1px solid #e0c860;padding:6px 10px}
.met{color:#0a6b0a;font-weight:bold}.unmet{color:#9a3b00;font-weight:bold}.none{color:#777}
.not-computed li{color:#555}figure{margin:0.8em 0}img{max-width:100%;border:1px solid #ddd}
dl.glossary dt{font-weight:bold;font-family:monospace}dl.glossary dd{margin:0 0 0.4em 1.5em}
"""
GOAL_MARKS = {True: ("met", "met"), False: ("unmet", "not met"), None: ("none", "-")}


def render_page(document: dict, outcomes) -> str:
    quick = document.get("mode", {}).get("kind") == "quick"
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>jawport validation report{' (quick)' if quick else ''}</title><style>{STYLE}</style></head><body>",
        f"<h1>jawport validation report{' (quick)' if quick else ''}</h1>",
        f"<p>jawport {escape(document['jawport_version'])}, generated {escape(document['generated_utc'])}"
        f" from <code>{escape(document['model_folder'])}</code>. It compares the ArtiSynth jaw model of Hannam et al. "
        "(2008), as rebuilt in DART, with its OpenSim and DART ports and its FMU, and with the figures of the "
        "seed thesis.</p>",
        _mode_notice(document.get("mode", {})),
        _goals(document.get("goals", [])),
        _contents(outcomes, document),
    ]
    parts += [_section(outcome) for outcome in outcomes]
    parts.append(_glossary(document.get("glossary", {})))
    parts.append(_missing_list("missing-summary", document["missing"]))
    parts.append("</body></html>")
    return "\n".join(p for p in parts if p) + "\n"


def _mode_notice(mode: dict) -> str:
    if mode.get("kind") not in ("quick", "custom"):
        return ""
    changed = "; ".join(f"{escape(name)} {cell_text(v['this_report'])} (full report: {cell_text(v['full_report'])})"
                        for name, v in mode.get("changed_settings", {}).items())
    title = "Quick report (jawport report --quick)" if mode["kind"] == "quick" else "Report with custom settings"
    return (f'<p id="report-mode" class="notice"><strong>{title}:</strong> shorter simulations and coarser '
            f"sampling than the full report, to check the pipeline; its figures are not the validation figures. "
            f"Changed: {changed}.</p>")


def _goals(goals: list[dict]) -> str:
    if not goals:
        return ""
    met = sum(1 for g in goals if g["met"] is True)
    known = sum(1 for g in goals if g["met"] is not None)
    rows = []
    for goal in goals:
        css, mark = GOAL_MARKS[goal["met"]]
        note = f" ({escape(goal['note'])})" if goal.get("note") else ""
        rows.append(f'<tr><td class="text">{escape(cell_text(goal["figure"]))}</td>'
                    f'<td class="text">{escape(cell_text(goal["value"]))}{note}</td>'
                    f'<td class="text">{escape(cell_text(goal["goal"]))}</td><td class="{css}">{mark}</td></tr>')
    return (f'<h2 id="summary">Summary: {met} of {known} goals met</h2>'
            '<p class="what">Each validation figure of the sections below, the goal it is held to and whether it is '
            'met.</p>'
            '<table id="validation-goals"><caption>Validation figures and their goals</caption><thead><tr>'
            "<th>figure</th><th>jawport</th><th>goal</th><th>met</th></tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


def _contents(outcomes, document: dict) -> str:
    items = "".join(f'<li><a href="#section-{o.name}">{escape(o.title)}</a>: {escape(o.description)}</li>'
                    for o in outcomes)
    items += '<li><a href="#glossary">Glossary</a>: the labels and abbreviations used above.</li>'
    if document["missing"]:
        items += (f'<li><a href="#missing-summary">Not computed</a>: {len(document["missing"])} figure(s) and '
                  "why.</li>")
    return f"<nav><h2>Contents</h2><ul>{items}</ul></nav>"


def _missing_list(element_id: str, entries: list[dict], heading: bool = True) -> str:
    if not entries:
        return f'<p id="{element_id}">Every figure was computed.</p>'
    items = "".join(
        f'<li><code>{escape(e["where"])}</code>{" (failed)" if e.get("failed") else ""}: {escape(e["reason"])}</li>'
        for e in entries)
    title = "<h2>Not computed</h2>" if heading else "<p>Not computed here:</p>"
    return f'<div id="{element_id}" class="not-computed">{title}<ul>{items}</ul></div>'


def _section(outcome) -> str:
    parts = [f'<section id="section-{outcome.name}"><h2>{escape(outcome.title)}</h2>']
    if outcome.description:
        parts.append(f'<p class="what">{escape(outcome.description)}</p>')
    parts.append(f'<p class="timing">Computed in {number_text(round(outcome.seconds, 1))} s.</p>')
    entries = missing_entries(outcome.data, outcome.name)
    if entries:
        parts.append(_missing_list(f"missing-{outcome.name}", entries, heading=False))
    parts += [_table(t) for t in outcome.tables]
    parts += [_figure(p) for p in outcome.plots]
    parts.append("</section>")
    return "\n".join(parts)


def _table(table) -> str:
    head = "".join(f"<th>{escape(c)}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in table.rows)
    caption = escape(cell_text(table.caption))
    html = (f'<table id="{escape(table.table_id)}"><caption>{caption}</caption>'
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    return f"<details><summary>{caption}</summary>{html}</details>" if table.folded else html


def _cell(value) -> str:
    text = escape(cell_text(value))
    return f'<td class="text">{text}</td>' if isinstance(value, str) else f"<td>{text}</td>"


def _figure(plot) -> str:
    return (f'<figure><img id="{escape(plot.plot_id)}" class="plot" alt="{escape(plot.title)}" '
            f'src="data:image/{plot.image_format};base64,{plot.image_base64}"><figcaption>{escape(plot.title)}'
            "</figcaption></figure>")


def _glossary(glossary: dict) -> str:
    if not glossary:
        return ""
    labels = "".join(f"<dt>{escape(k)}</dt><dd>{escape(v)}</dd>" for k, v in glossary.get("labels", {}).items())
    muscles = glossary.get("muscles", {})
    sides = ", ".join(f"{k} = {v}" for k, v in glossary.get("sides", {}).items())
    rows = "" if "missing" in muscles else "".join(
        f"<tr><td>{escape(k)}</td><td class=\"text\">{escape(v)}</td></tr>" for k, v in muscles.items())
    rows += "".join(f"<tr><td>{escape(k)}</td><td class=\"text\">{escape(v)}</td></tr>"
                    for k, v in glossary.get("compartments", {}).items())
    return ('<section id="glossary"><h2>Glossary</h2><p class="what">The labels of the tables and plots, and the '
            f"muscle abbreviations; a muscle's name is its side ({escape(sides)}) and its abbreviation "
            "(lat = left anterior temporal).</p>"
            f'<dl class="glossary">{labels}</dl>'
            '<table id="glossary-muscles"><caption>Muscle abbreviations</caption><thead><tr><th>abbreviation</th>'
            f"<th>muscle</th></tr></thead><tbody>{rows}</tbody></table></section>")
