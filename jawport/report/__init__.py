"""The validation report: every figure comparing the ports, as ``report.json`` and ``index.html``.

Each section is a module with ``compute(context) -> dict`` (the figures, computed by calling
the capability's own functions) and ``plots(data) -> list[Plot]`` (pictures made from those
figures only). A section whose capability cannot be imported or fails is recorded as
``{"missing": reason}``; the rest of the report is still built.
"""
