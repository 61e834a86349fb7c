"""The self-contained ``index.html``: inline CSS, tables, plots as embedded base64 PNG."""

from __future__ import annotations

from html import escape

from jawport.report.jsonable import missing_entries

STYLE = """
body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.85em}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}
th{background:#eee}td:first-child,th:first-child{text-align:left}
caption{font-weight:bold;text-align:left;padding:4px 0}
.missing{color:#a00}figure{margin:0.8em 0}img{max-width:100%;border:1px solid #ddd}
"""


def render_page(document: dict, outcomes) -> str:
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>jawport validation report</title><style>{STYLE}</style></head><body>",
        "<h1>jawport validation report</h1>",
        f"<p>jawport {escape(document['jawport_version'])}, generated {escape(document['generated_utc'])}"
        f" from <code>{escape(document['model_folder'])}</code>.</p>",
        _missing_list("missing-summary", document["missing"]),
        _contents(outcomes),
    ]
    parts += [_section(outcome) for outcome in outcomes]
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _contents(outcomes) -> str:
    items = "".join(f'<li><a href="#section-{o.name}">{escape(o.title)}</a></li>' for o in outcomes)
    return f"<nav><ul>{items}</ul></nav>"


def _missing_list(element_id: str, entries: list[dict]) -> str:
    if not entries:
        return f'<p id="{element_id}">Nothing is missing.</p>'
    items = "".join(
        f'<li class="missing"><code>{escape(e["where"])}</code>: {escape(e["reason"])}</li>' for e in entries
    )
    return f'<div id="{element_id}"><p class="missing">Missing:</p><ul>{items}</ul></div>'


def _section(outcome) -> str:
    parts = [f'<section id="section-{outcome.name}"><h2>{escape(outcome.title)}</h2>',
             f"<p>Computed in {outcome.seconds:.1f} s.</p>"]
    entries = missing_entries(outcome.data, outcome.name)
    if entries:
        parts.append(_missing_list(f"missing-{outcome.name}", entries))
    parts += [_table(t) for t in outcome.tables]
    parts += [_figure(p) for p in outcome.plots]
    parts.append("</section>")
    return "\n".join(parts)


def _table(table) -> str:
    head = "".join(f"<th>{escape(c)}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>" for row in table.rows)
    return (f'<table id="{escape(table.table_id)}"><caption>{escape(table.caption)}</caption>'
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


def _cell(value) -> str:
    if value is None:
        return "&ndash;"
    if isinstance(value, float):
        return f"{value:.6g}"
    return escape(str(value))


def _figure(plot) -> str:
    return (f'<figure><img id="{escape(plot.plot_id)}" class="plot" alt="{escape(plot.title)}" '
            f'src="data:image/png;base64,{plot.png_base64}"><figcaption>{escape(plot.title)}'
            "</figcaption></figure>")
