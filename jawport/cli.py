"""The ``jawport`` command line: one subcommand per module, each module owning its parser.

Every subcommand module defines ``add_parser(subparsers)``, which registers its parser and
sets ``handler`` to a function taking the parsed arguments and returning an exit code.
Errors a user can fix (:class:`~jawport.errors.JawportError`) become one line on stderr.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from jawport.errors import JawportError
from jawport.version import __version__

COMMAND_MODULES = (
    "jawport.commands.convert",
    "jawport.commands.simulate",
    "jawport.commands.report",
    "jawport.commands.fmu",
    "jawport.commands.inverse",
    "jawport.commands.artisynth_probe",
    "jawport.commands.sweep",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jawport",
        description="Port the ArtiSynth Hannam et al. 2008 jaw model to OpenSim, DART and FMI.",
    )
    parser.add_argument("--version", action="version", version=f"jawport {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help()
        return 2
    try:
        return int(args.handler(args) or 0)
    except JawportError as error:
        print(f"jawport: error: {error}", file=sys.stderr)
        return error.exit_code


if __name__ == "__main__":
    sys.exit(main())
